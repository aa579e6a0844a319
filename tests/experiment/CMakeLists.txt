waggle_add_test(runner_test runner_test.cc LIBS waggle_experiment)
waggle_add_test(output_test output_test.cc LIBS waggle_experiment)
waggle_add_test(journal_test journal_test.cc LIBS waggle_experiment)
waggle_add_test(crowd_test crowd_test.cc LIBS waggle_experiment)
