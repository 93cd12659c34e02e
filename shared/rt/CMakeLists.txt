# Real-time primitives: lock-free handoff (triple buffer, SPSC ring), histograms, clocks.
imp_library(imp_rt SOURCES histogram.cpp DEPS Threads::Threads)
