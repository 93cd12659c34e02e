# Code compiled by both host and target.
imp_add_subdirectories()
