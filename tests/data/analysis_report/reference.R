# Reference values for tests/analysis_report/paper_tables_test.cpp.
# Run from this folder: Rscript reference.R  (R 4.2, car 3.1, afex 1.2 from Debian).
# outcomes.csv was generated once with numpy (seed 20081): 18 subjects x 3 sets x 3 methods,
# regions by the demo's Latin square, ROI % and dwell with a planted method effect.
suppressMessages({library(car); library(afex)})
options(contrasts=c("contr.sum","contr.poly"))
d <- read.csv("outcomes.csv", stringsAsFactors=TRUE)
d$dwell_s <- d$dwell_ms/1000
p <- function(label, x) cat(sprintf("%s %.12g\n", label, x))
for (dv in c("roi_percent","dwell_s")) {
  a <- Anova(lm(as.formula(paste(dv,"~ method*image_set")), data=d), type=3)
  p(paste(dv,"all method F"), a["method","F value"]); p(paste(dv,"all method p"), a["method","Pr(>F)"]); p(paste(dv,"all df_error"), a["Residuals","Df"])
  for (s in c("golfball","relief","creatures")) {
    ds <- droplevels(d[d$image_set==s,])
    a <- Anova(lm(as.formula(paste(dv,"~ method*region")), data=ds), type=3)
    p(paste(dv,s,"method F"), a["method","F value"]); p(paste(dv,s,"region F"), a["region","F value"]); p(paste(dv,s,"df_error"), a["Residuals","Df"])
  }
  gp <- droplevels(d[d$method!="original",])
  a <- Anova(lm(as.formula(paste(dv,"~ method*image_set")), data=gp), type=3)
  p(paste(dv,"gp method F"), a["method","F value"]); p(paste(dv,"gp df_error"), a["Residuals","Df"])
  op <- droplevels(d[d$method!="gaussian",])
  a <- Anova(lm(as.formula(paste(dv,"~ method*image_set")), data=op), type=3)
  p(paste(dv,"op method F"), a["method","F value"])
  r <- aov_ez("subject", dv, d, within=c("method","image_set"))
  t <- anova(r, correction="none"); g <- summary(r)$pval.adjustments
  p(paste(dv,"rm all method F"), t["method","F"]); p(paste(dv,"rm all method GG eps"), g["method","GG eps"]); p(paste(dv,"rm all method p_gg"), g["method","Pr(>F[GG])"])
  r <- aov_ez("subject", dv, droplevels(d[d$image_set=="relief",]), within=c("method"))
  t <- anova(r, correction="none"); p(paste(dv,"rm relief method F"), t["method","F"])
}
for (s in c("golfball","relief","creatures")) {
  ds <- d[d$image_set==s,]
  w <- reshape(ds[,c("subject","method","roi_percent")], idvar="subject", timevar="method", direction="wide")
  for (pr in list(c("original","gaussian"),c("original","persuasion"),c("gaussian","persuasion"))) {
    tt <- t.test(w[[paste0("roi_percent.",pr[1])]], w[[paste0("roi_percent.",pr[2])]], paired=TRUE)
    p(paste("t",s,pr[1],pr[2],"t"), tt$statistic); p(paste("t",s,pr[1],pr[2],"p"), tt$p.value)
  }
  for (m in c("original","gaussian","persuasion")) { x <- ds$dwell_ms[ds$method==m]/1000; p(paste("dwell",s,m,"mean"), mean(x)); p(paste("dwell",s,m,"sd"), sd(x)) }
}
