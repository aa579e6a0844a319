# The bridge to external programs (waggle emulate): UDP on Boost.Asio, kept
# out of waggle_net so the radio itself needs no networking.
add_library(waggle_bridge protocol.cc bridge.cc)
target_include_directories(waggle_bridge PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(waggle_bridge PUBLIC waggle_net waggle_core PRIVATE Boost::boost Threads::Threads)

# The C++ example of an external node (clients/example_robot.cc).
add_executable(waggle_example_robot clients/example_robot.cc)
target_link_libraries(waggle_example_robot PRIVATE waggle_bridge Boost::boost Threads::Threads)
