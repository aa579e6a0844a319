waggle_add_test(world_test grid_test.cc arena_test.cc swarm_test.cc footbot_physics_test.cc footbot_proximity_test.cc LIBS waggle_world)
