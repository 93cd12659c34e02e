imp_test(config_test SOURCES config_test.cpp DEPS imp_config)
