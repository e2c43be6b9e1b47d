topex_add_library(topex_config
  SOURCES config_loader.cpp
  PUBLIC_DEPS topex_mission topex_planning topex_sim yaml-cpp)
