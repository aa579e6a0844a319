waggle_add_test(core_test
  time_test.cc
  event_queue_test.cc
  simulator_test.cc
  rng_test.cc
  stats_test.cc
  fmath_test.cc
  LIBS waggle_core)
