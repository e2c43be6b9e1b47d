find_package(nlohmann_json 3 REQUIRED)

topex_add_test(test_mavlink_codec SOURCES test_codec.cpp DEPS topex_mavlink)
topex_add_test(test_mavlink_datagram_parser SOURCES test_datagram_parser.cpp DEPS topex_mavlink)
topex_add_test(test_mavlink_vectors SOURCES test_vectors.cpp
  DEPS topex_mavlink nlohmann_json::nlohmann_json)

# The node-mavlink cross-check skips itself when node or tools/mavlink_peer/node_modules is absent.
find_program(TOPEX_NODE_EXECUTABLE node)
if(NOT TOPEX_NODE_EXECUTABLE)
  set(TOPEX_NODE_EXECUTABLE "")
endif()
topex_add_test(test_mavlink_node_peer SOURCES test_node_peer.cpp
  DEPS topex_mavlink nlohmann_json::nlohmann_json)
target_compile_definitions(test_mavlink_node_peer PRIVATE
  TOPEX_NODE_EXECUTABLE="${TOPEX_NODE_EXECUTABLE}")

# Signing: known answers, every verifier verdict, key files, and the node-mavlink cross-check
# (tools/mavlink_peer/sign.js), which skips itself like the one above.
find_package(OpenSSL REQUIRED)
topex_add_test(test_mavlink_signing SOURCES test_signing.cpp DEPS topex_mavlink OpenSSL::Crypto)
topex_add_test(test_mavlink_signing_key SOURCES test_signing_key.cpp DEPS topex_mavlink)
topex_add_test(test_mavlink_signing_node_peer SOURCES test_signing_node_peer.cpp
  DEPS topex_mavlink nlohmann_json::nlohmann_json)
target_compile_definitions(test_mavlink_signing_node_peer PRIVATE
  TOPEX_NODE_EXECUTABLE="${TOPEX_NODE_EXECUTABLE}")
