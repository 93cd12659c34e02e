# Wire contracts: capacities, the CAN frame layout, DDS IDL and the Cyclone configurations.
imp_library(imp_protocol)
imp_add_subdirectories()
