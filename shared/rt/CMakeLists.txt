# Real-time primitives: lock-free handoff (triple buffer, SPSC ring), histograms, clocks; and
# the work sharing of the host's FEM loops (work_sharing.hpp).
imp_library(imp_rt SOURCES histogram.cpp work_sharing.cpp DEPS Threads::Threads)
