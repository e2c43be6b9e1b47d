find_package(nlohmann_json 3 REQUIRED)

topex_add_test(test_mavlink_codec SOURCES test_codec.cpp DEPS topex_mavlink)
topex_add_test(test_mavlink_datagram_parser SOURCES test_datagram_parser.cpp DEPS topex_mavlink)
topex_add_test(test_mavlink_vectors SOURCES test_vectors.cpp
  DEPS topex_mavlink nlohmann_json::nlohmann_json)
