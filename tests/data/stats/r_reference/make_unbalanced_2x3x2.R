# Deterministic unbalanced 2x3x2 between-subjects data set for Type I/II/III tests.
set.seed(20081014)
A <- c("a1","a2"); B <- c("b1","b2","b3"); C <- c("c1","c2")
rows <- list()
for (a in A) for (b in B) for (cc in C) {
  n <- sample(2:5, 1)
  mu <- 10 + (a=="a2")*1.5 + (b=="b2")*0.7 - (b=="b3")*1.1 + (cc=="c2")*0.4 + (a=="a2" & b=="b3")*1.3
  y <- round(mu + rnorm(n, sd=1.2), 3)
  rows[[length(rows)+1]] <- data.frame(A=a, B=b, C=cc, y=y)
}
d <- do.call(rbind, rows)
d <- d[sample(nrow(d)), ]
# Run from tests/data/stats: Rscript r_reference/make_unbalanced_2x3x2.R
write.csv(d, "unbalanced_2x3x2.csv", row.names=FALSE, quote=FALSE)
