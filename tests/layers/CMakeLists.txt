waggle_add_test(layers_test layers_test.cc)
