# HMAC-SHA256 message authentication (OpenSSL libcrypto), key files and replay counters.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
imp_library(imp_shared_auth SOURCES hmac.cpp PRIVATE_DEPS OpenSSL::Crypto)
