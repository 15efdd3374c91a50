# Backend tests: one sc_add_test per file.
