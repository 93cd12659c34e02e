# The pipeline on simulator frames (MuJoCo + renderer in process): native only.
imp_test(pipeline_test SOURCES pipeline_test.cpp DEPS imp_host_pipeline imp_sim imp_surface
         LABELS integration native_only TIMEOUT 600)
imp_test(snapshot_file_test SOURCES snapshot_file_test.cpp DEPS imp_host_pipeline)
