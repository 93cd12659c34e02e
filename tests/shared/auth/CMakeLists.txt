imp_test(hmac_test SOURCES hmac_test.cpp DEPS imp_shared_auth LABELS unit TIMEOUT 30)
