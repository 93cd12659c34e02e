# The CAN wire contract: the 16-byte frame (can_frame.hpp) and the MIT mini-cheetah impedance
# codec (mit_frame.hpp). No dependencies; pure and allocation-free.
imp_library(imp_can_codec SOURCES mit_frame.cpp)
