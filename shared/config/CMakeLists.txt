# The typed configuration layer (TOML through toml++, kept inside config.cpp).
imp_library(imp_config SOURCES config.cpp)
target_include_directories(imp_config SYSTEM PRIVATE ${IMP_TOMLPP_INCLUDE})
