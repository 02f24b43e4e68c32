suppressMessages({library(car); library(afex)})
options(digits=17, contrasts=c("contr.sum","contr.poly"))
# Run from tests/data/stats: Rscript r_reference/anova_reference.R (R 4.x, car 3.1.1, afex 1.2.1)
P <- "."
show <- function(label, a) { cat("##", label, "\n"); df <- as.data.frame(a); cat(sprintf("%-12s SS=%.17g df=%.17g F=%.17g p=%.17g\n", rownames(df), df[["Sum Sq"]], df[["Df"]], df[["F value"]], df[["Pr(>F)"]]), sep="") }
d <- read.csv(file.path(P, "unbalanced_2x3x2.csv"))
m <- lm(y ~ A * B * C, d)
show("u232 I", anova(m)); show("u232 II", Anova(m, type=2)); show("u232 III", Anova(m, type=3))
d <- read.csv(file.path(P, "pingouin", "anova2_unbalanced.csv"), fileEncoding="UTF-8-BOM")
m <- lm(Scores ~ Diet * Exercise, d)
show("unb I", anova(m)); show("unb II", Anova(m, type=2)); show("unb III", Anova(m, type=3))
d <- read.csv(file.path(P, "pingouin", "anova2.csv"), fileEncoding="UTF-8-BOM")
show("anova2 III", Anova(lm(Yield ~ Blend * Crop, d), type=3))
rm <- function(label, a) { cat("##", label, "\n"); t <- a$anova_table; s <- summary(a)
  u <- s$univariate.tests; print(u[, c(1,3)], digits=17)
  cat(sprintf("%-12s df=%.17g dfe=%.17g F=%.17g p=%.17g pes=%.17g ges=%.17g\n", rownames(t), t[["num Df"]], t[["den Df"]], t[["F"]], t[["Pr(>F)"]], t[["pes"]], t[["ges"]]), sep="")
  e <- s$pval.adjustments; if (length(e)) cat(sprintf("%-12s gg=%.17g pgg=%.17g hf=%.17g phf=%.17g\n", rownames(e), e[,1], e[,2], e[,3], e[,4]), sep="") }
d <- read.csv(file.path(P, "pingouin", "rm_anova2.csv"), fileEncoding="UTF-8-BOM")
rm("rm_anova2", aov_ez("Subject", "Performance", d, within=c("Time","Metric"), anova_table=list(correction="none", es=c("ges","pes"))))
d <- read.csv(file.path(P, "pingouin", "mixed_anova.csv"))
rm("rm Time", aov_ez("Subject", "Scores", d, within="Time", anova_table=list(correction="none", es=c("ges","pes"))))
rm("mixed", aov_ez("Subject", "Scores", d, within="Time", between="Group", anova_table=list(correction="none", es=c("ges","pes"))))
du <- d[!(d$Subject %in% 0:4), ]
rm("mixed unbalanced", aov_ez("Subject", "Scores", du, within="Time", between="Group", anova_table=list(correction="none", es=c("ges","pes"))))
d <- read.csv(file.path(P, "unbalanced_2x3x2.csv"))
show("u232 B*A I", anova(lm(y ~ B * A, d)))
# Two within factors and an unbalanced between factor: rm_anova2 with
# Group = g1 for subjects 1-4, g2 for 5-10.
d <- read.csv(file.path(P, "pingouin", "rm_anova2.csv"), fileEncoding="UTF-8-BOM")
d$Group <- ifelse(d$Subject <= 4, "g1", "g2")
rm("rm_anova2 + Group", aov_ez("Subject", "Performance", d, within=c("Time","Metric"), between="Group", anova_table=list(correction="none", es=c("ges","pes"))))
