waggle_add_test(waggle_net_test
  frame_test.cc
  channel_test.cc
  medium_test.cc
  trace_test.cc
  coalesce_test.cc
  LIBS waggle_net waggle_core PkgConfig::PCAP)

# The packet and channel subcommands, end to end through the waggle binary.
if(TARGET waggle)
  add_test(NAME net_cli.packet_encode
    COMMAND waggle packet encode --x 17 --y 42 --state has_block --entity 7 --tau 0.5)
  set_tests_properties(net_cli.packet_encode PROPERTIES PASS_REGULAR_EXPRESSION "^112a03000780\n$")
  add_test(NAME net_cli.packet_decode COMMAND waggle packet decode 112a03000780)
  set_tests_properties(net_cli.packet_decode PROPERTIES PASS_REGULAR_EXPRESSION
    "^x 17\ny 42\nstate has_block\nentity 7\npheromone 128\ntau 0.50196")
  # Bad input: a one-line message and exit code 2.
  foreach(bad "packet decode 112a03010780" "packet decode 11zz" "packet decode 112a030007"
              "packet encode --x 256 --y 0 --state empty" "packet encode --x 1 --y 1 --state full"
              "packet encode --x 1 --y 1 --state empty --tau 1.5" "packet encode --y 1 --state empty"
              "packet frob")
    string(REPLACE " " "_" name "${bad}")
    add_test(NAME "net_cli.bad.${name}"
      COMMAND sh -c "out=$($<TARGET_FILE:waggle> ${bad} 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && [ -n \"$out\" ] && [ $(printf '%s\\n' \"$out\" | wc -l) -eq 1 ]")
  endforeach()
  # A bad channel spec: exit 2, the spec quoted with a caret under the fault.
  add_test(NAME net_cli.bad.channel_check
    COMMAND sh -c "out=$($<TARGET_FILE:waggle> channel check 'range(2) | bernuolli(0.1)' 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && printf '%s\\n' \"$out\" | grep -qx '             ^^^^^^^^^'")
  add_test(NAME net_cli.channel_check COMMAND waggle channel check "range(2) | bernoulli(0.1)")
  set_tests_properties(net_cli.channel_check PROPERTIES PASS_REGULAR_EXPRESSION
    "channel range\\(2\\) \\| bernoulli\\(0.1\\) \\| delay\\(const, 200ms\\)")
  # The occlude stage is listed, and says where it does not apply.
  add_test(NAME net_cli.channel_stages_occlude COMMAND waggle channel stages)
  set_tests_properties(net_cli.channel_stages_occlude PROPERTIES PASS_REGULAR_EXPRESSION
    "\nocclude +occlude: lost when another node's body blocks the line \\(not applied by channel sample\\)\n")
  add_test(NAME net_cli.channel_check_occlude
    COMMAND waggle channel check "range(2) | occlude | bernoulli(0.1) | delay(const, 200ms)")
  set_tests_properties(net_cli.channel_check_occlude PROPERTIES PASS_REGULAR_EXPRESSION
    "^channel range\\(2\\) \\| occlude \\| bernoulli\\(0.1\\) \\| delay\\(const, 200ms\\)\n")
endif()

# The bridge to external programs (waggle emulate): its datagrams, and the
# bridge in one process with UDP sockets of the test.
waggle_add_test(waggle_bridge_test
  bridge/protocol_test.cc
  bridge/bridge_test.cc
  LIBS waggle_bridge waggle_net waggle_core Boost::boost Threads::Threads)

# The Python client's packet codec against the vectors the C++ codec is tested on.
add_test(NAME Codec.PythonClientMatchesVectors
  COMMAND sh -c "command -v python3 >/dev/null 2>&1 || { echo 'skipped: no python3'; exit 77; }; exec python3 ${CMAKE_CURRENT_SOURCE_DIR}/bridge/codec_test.py ${CMAKE_SOURCE_DIR}")
set_tests_properties(Codec.PythonClientMatchesVectors PROPERTIES SKIP_RETURN_CODE 77)

# waggle emulate end to end with Python nodes (tests/net/bridge/emulate_test.py):
# loss and latency between two nodes, a node inside set 9's swarm, garbage
# and a flood, and the viewer beside the bridge. Skipped (exit 77) without python3.
if(TARGET waggle)
  foreach(case loss mixed garbage view)
    add_test(NAME Emulate.${case}
      COMMAND sh -c "command -v python3 >/dev/null 2>&1 || { echo 'skipped: no python3'; exit 77; }; exec python3 ${CMAKE_CURRENT_SOURCE_DIR}/bridge/emulate_test.py $<TARGET_FILE:waggle> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/emulate ${case}")
    # Alone: their timing checks measure the emulator, not a crowded machine.
    set_tests_properties(Emulate.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
  endforeach()
endif()

# The Wireshark dissector (tools/wireshark/waggle.lua) through tshark on a
# capture of a short set 9 run, every field against the capture's bytes and
# the link trace. Skipped (exit 77) without python3 or tshark.
if(TARGET waggle)
  add_test(NAME Wireshark.DissectorDecodesASet9Run
    COMMAND sh -c "command -v python3 >/dev/null 2>&1 || { echo 'skipped: no python3'; exit 77; }; exec python3 ${CMAKE_CURRENT_SOURCE_DIR}/wireshark_test.py $<TARGET_FILE:waggle> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/wireshark"
  )
  set_tests_properties(Wireshark.DissectorDecodesASet9Run PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
