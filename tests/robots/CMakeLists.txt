waggle_add_test(robots_test belief_grid_test.cc comm_policy_test.cc controller_test.cc forager_test.cc fordyca_rules_test.cc message_test.cc reading_options_test.cc LIBS waggle_robots)
