import matplotlib

matplotlib.use("Agg")

import ilc_gym  # noqa: F401  (registers the env ids)
