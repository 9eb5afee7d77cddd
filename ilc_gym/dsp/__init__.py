"""Signal-processing building blocks of the learning laws (imports nothing else of ilc_gym)."""
