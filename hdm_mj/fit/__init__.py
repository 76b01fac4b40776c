"""Fitting a mount to measurements: measured data, free parameters by TOML key, the fit, its
statistics and identifiability diagnosis, and the fitted parameter file.

```python
from hdm_mj.fit import fit_mount, read_stiffness_csv

res = fit_mount(read_stiffness_csv("measured.csv"), "start.toml",
                ["track.resistance", "upper_chamber.compliance"], method="time")
print(res.summary())
res.write("fit-out")           # fitted.toml, fit.csv, residuals.csv, fit_overlay.png, fit_residuals.png
res.model                      # the fitted MountModel
res.trusted, res.quality       # the quality gate: residual against the noise, parameters on a bound
```
"""

from .evaluate import FitError, MountEvaluator, si_document
from .keys import FreeParameter, apply_values, free_parameters, parse_bounds
from .measured import (
    MeasuredDataError, MeasuredStiffness, first_harmonics, read_rubber_table, read_stiffness_csv, read_time_histories,
)
from .quality import FitQuality
from .solve import FitResult, fit_mount, read_start
from .statistics import Combination, FitStatistics, fit_statistics

__all__ = ["fit_mount", "FitResult", "read_start", "FitError", "MountEvaluator", "si_document", "FreeParameter",
           "free_parameters", "apply_values", "parse_bounds", "MeasuredStiffness", "MeasuredDataError",
           "read_stiffness_csv", "read_rubber_table", "read_time_histories", "first_harmonics", "Combination",
           "FitStatistics", "fit_statistics", "FitQuality"]
