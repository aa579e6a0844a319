waggle_add_test(claims_test claims_test.cc LIBS waggle_analysis)
waggle_add_test(prose_test prose_test.cc LIBS waggle_analysis)
