waggle_add_test(runner_test runner_test.cc LIBS waggle_experiment)
