# Tests of shared/rt: single-threaded semantics (unit) and two-thread stress of the lock-free
# handoffs (tsan: tools/test runs them under ThreadSanitizer).
imp_test(rt_primitives_test SOURCES rt_primitives_test.cpp DEPS imp_rt TIMEOUT 60)
imp_test(rt_handoff_stress_test SOURCES rt_handoff_stress_test.cpp DEPS imp_rt LABELS tsan
         TIMEOUT 300)
imp_test(work_sharing_test SOURCES work_sharing_test.cpp DEPS imp_rt LABELS unit tsan
         TIMEOUT 120)
