suppressMessages({library(car); library(afex); library(pwr)})
options(digits=17, contrasts=c("contr.sum","contr.poly"))
# Run from tests/data/stats: Rscript r_reference/all_reference.R (R 4.x, car 3.1.1, afex 1.2.1, pwr 1.3.0)
P <- "."
pr <- function(label, tab) { cat("## ", label, "\n"); print(tab, digits=17) }
# --- between-subjects, pingouin anova2 (balanced) and anova2_unbalanced
for (f in c("anova2", "anova2_unbalanced")) {
  d <- read.csv(file.path(P, "pingouin", paste0(f, ".csv")), fileEncoding="UTF-8-BOM")
  if (f == "anova2") m <- lm(Yield ~ Blend * Crop, d) else m <- lm(Scores ~ Diet * Exercise, d)
  pr(paste(f, "type1"), anova(m)); pr(paste(f, "type2"), Anova(m, type=2)); pr(paste(f, "type3"), Anova(m, type=3))
}
d <- read.csv(file.path(P, "unbalanced_2x3x2.csv"))
m <- lm(y ~ A * B * C, d)
pr("u232 type1", anova(m)); pr("u232 type2", Anova(m, type=2)); pr("u232 type3", Anova(m, type=3))
m2 <- lm(y ~ B * A, d); pr("u232 B*A type1", anova(m2))
pr("u232 oneway B", anova(lm(y ~ B, d)))
# --- repeated measures
d <- read.csv(file.path(P, "pingouin", "rm_anova2.csv"), fileEncoding="UTF-8-BOM")
a <- aov_ez("Subject", "Performance", d, within=c("Time","Metric"), anova_table=list(correction="none", es=c("ges","pes")))
pr("rm_anova2 none", a$anova_table)
s <- summary(a); pr("rm_anova2 univariate", s$univariate.tests); pr("rm_anova2 eps", s$pval.adjustments)
d <- read.csv(file.path(P, "pingouin", "mixed_anova.csv"))
a <- aov_ez("Subject", "Scores", d, within="Time", anova_table=list(correction="none", es=c("ges","pes")))
pr("oneway rm Time", a$anova_table); s <- summary(a); pr("oneway rm eps", s$pval.adjustments)
a <- aov_ez("Subject", "Scores", d, within="Time", between="Group", anova_table=list(correction="none", es=c("ges","pes")))
pr("mixed", a$anova_table); s <- summary(a); pr("mixed univariate", s$univariate.tests); pr("mixed eps", s$pval.adjustments)
# unbalanced mixed: drop subjects 0..4 of Control
du <- d[!(d$Subject %in% 0:4), ]
a <- aov_ez("Subject", "Scores", du, within="Time", between="Group", anova_table=list(correction="none", es=c("ges","pes")))
pr("mixed unbalanced", a$anova_table); s <- summary(a); pr("mixed unbalanced eps", s$pval.adjustments)
# --- t tests
x <- sleep$extra[1:10]; y <- sleep$extra[11:20]
pr("sleep paired", t.test(x, y, paired=TRUE)); print(mean(x-y)/sd(x-y), digits=17)
pr("sleep paired less", t.test(x, y, paired=TRUE, alternative="less"))
pr("sleep student", t.test(x, y, var.equal=TRUE)); print((mean(x)-mean(y))/sqrt((var(x)+var(y))/2), digits=17)
pr("sleep welch", t.test(x, y)); 
pr("sleep welch greater", t.test(x, y, alternative="greater"))
pr("sleep one-sample mu=0.5", t.test(x, mu=0.5)); print((mean(x)-0.5)/sd(x), digits=17)
w <- c(3.1, 2.4, 5.6, 4.4, 3.9, 2.8, 4.1); pr("welch unequal n", t.test(x, w))
print(c(mean(x)-mean(w), (mean(x)-mean(w))/sqrt((9*var(x)+6*var(w))/15)), digits=17)
# --- corrections
p <- c(0.01, 0.04, 0.03, 0.005, 0.2, NA, 0.5)
print(p.adjust(p, "holm"), digits=17); print(p.adjust(p, "bonferroni"), digits=17)
# --- power
pr("t two.sample", pwr.t.test(n=20, d=0.5, sig.level=0.05, type="two.sample"))
pr("t paired", pwr.t.test(n=18, d=0.8, sig.level=0.05, type="paired"))
pr("t one.sample greater", pwr.t.test(n=15, d=0.6, sig.level=0.05, type="one.sample", alternative="greater"))
pr("t one.sample less", pwr.t.test(n=15, d=-0.6, sig.level=0.01, type="one.sample", alternative="less"))
pr("t n two.sample", pwr.t.test(d=0.5, power=0.8, sig.level=0.05, type="two.sample"))
pr("t n paired", pwr.t.test(d=0.3, power=0.9, sig.level=0.05, type="paired"))
pr("anova power", pwr.anova.test(k=3, n=20, f=0.25, sig.level=0.05))
pr("anova n", pwr.anova.test(k=4, f=0.25, power=0.8, sig.level=0.05))
pr("f2 power", pwr.f2.test(u=2, v=50, f2=0.15, sig.level=0.05))
# exact roots (tight tolerance) of the same power functions
tpow <- function(n, d, s, a, alt) { nu <- (n-1)*s; ncp <- sqrt(n/s)*d
  if (alt=="two") { q <- qt(a/2, nu, lower=FALSE); pt(q, nu, ncp, lower=FALSE) + pt(-q, nu, ncp, lower=TRUE) }
  else pt(qt(a, nu, lower=FALSE), nu, ncp, lower=FALSE) }
cat("exact n two.sample d=.5 p=.8: "); print(uniroot(function(n) tpow(n,0.5,2,0.05,"two")-0.8, c(2+1e-10,1e9), tol=1e-14)$root, digits=17)
cat("exact n paired d=.3 p=.9: "); print(uniroot(function(n) tpow(n,0.3,1,0.05,"two")-0.9, c(2+1e-10,1e9), tol=1e-14)$root, digits=17)
apow <- function(n,k,f,a) { l <- k*n*f^2; pf(qf(a,k-1,(n-1)*k,lower=FALSE),k-1,(n-1)*k,l,lower=FALSE) }
cat("exact anova n k=4 f=.25 p=.8: "); print(uniroot(function(n) apow(n,4,0.25,0.05)-0.8, c(2+1e-10,1e5), tol=1e-14)$root, digits=17)
