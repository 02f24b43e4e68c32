# Second, independent reference (statsmodels 0.13.5, scipy 1.10.1):
# /usr/bin/python3 r_reference/statsmodels_check.py, run from tests/data/stats.
import pandas as pd
import statsmodels.formula.api as smf
from statsmodels.stats.anova import anova_lm, AnovaRM
from scipy import stats
pd.set_option("display.precision", 17)
d = pd.read_csv("unbalanced_2x3x2.csv").rename(columns={"C": "Cf"})  # patsy reserves C
for typ, formula in [(1, "y ~ A * B * Cf"), (2, "y ~ A * B * Cf"),
                     (3, "y ~ C(A, Sum) * C(B, Sum) * C(Cf, Sum)")]:
    print("## type", typ)
    print(anova_lm(smf.ols(formula, d).fit(), typ=typ)[["sum_sq", "df", "F", "PR(>F)"]].to_string(float_format=lambda v: "%.17g" % v))
rm = pd.read_csv("pingouin/rm_anova2.csv", encoding="utf-8-sig")
print("## AnovaRM rm_anova2")
print(AnovaRM(rm, "Performance", "Subject", within=["Time", "Metric"]).fit().anova_table.to_string(float_format=lambda v: "%.17g" % v))
x = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0]
y = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4]
print("## scipy ttest_rel", "%.17g %.17g" % tuple(stats.ttest_rel(x, y)))
print("## scipy ttest_ind welch", "%.17g %.17g" % tuple(stats.ttest_ind(x, y, equal_var=False)))
