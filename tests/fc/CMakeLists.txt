topex_add_test(test_fc_ned_enu SOURCES test_ned_enu.cpp DEPS topex_fc)
topex_add_test(test_fc_link SOURCES test_fc_link.cpp DEPS topex_fc)
topex_add_test(test_fc_udp SOURCES test_endpoint_udp.cpp DEPS topex_fc)
topex_add_test(test_fc_hot_path_alloc SOURCES test_hot_path_alloc.cpp DEPS topex_fc)
