# Independent values for reports/stats_test.cc (NoncentralTCdf, TTestPower,
# SeedsForPower, MinimalDetectableEffect): R's pt() with ncp and
# power.t.test(type = "paired", strict = TRUE). Run: Rscript reports/testdata/independent_power.R
# (Debian: apt-get install r-base-core); its output is written into the test.
options(digits=15)
cat("pt\n")
for (a in list(c(1.5,4,1), c(2.776,4,2.5), c(-1,2,0.5), c(0.3,9,-1.2), c(3,30,2), c(10,5,8), c(2,4,0))) cat(a, pt(a[1],a[2],ncp=a[3]), "\n")
cat("power\n")
for (a in list(c(5,5.7,10), c(5,2.8,3), c(3,5.7,15), c(10,1,1), c(5,8.3,12), c(20,0.5,1))) cat(a, power.t.test(n=a[1],delta=a[2],sd=a[3],type="paired",strict=TRUE)$power, "\n")
cat("n\n")
for (a in list(c(5.7,10), c(2.8,3), c(8.3,12), c(1,1))) { r <- power.t.test(delta=a[1],sd=a[2],power=0.8,type="paired",strict=TRUE); cat(a, r$n, ceiling(r$n), "\n") }
cat("mde\n")
for (a in list(c(5,10), c(3,15), c(10,1))) cat(a, power.t.test(n=a[1],sd=a[2],power=0.8,type="paired",strict=TRUE)$delta, "\n")
options(digits=15)
pw <- function(d, se, df) 1 - pt(qt(0.975, df), df, ncp=d/se) + pt(-qt(0.975, df), df, ncp=d/se)
mde <- function(se, df) uniroot(function(d) pw(d, se, df) - 0.8, c(1e-9, 100*se), tol=1e-13)$root
a <- c(77.0, 74.0, 79.0, 75.0, 76.5); b <- c(75.0, 77.0, 75.0, 76.0, 75.5); d <- a-b
cat("noisy paired se", sd(d)/sqrt(5), "mde", mde(sd(d)/sqrt(5), 4), "\n")
h <- c(78.2, 75.9, 80.1, 77.4, 79.0); l <- c(71.5, 72.8, 70.9, 73.0, 71.2)
se <- sqrt(var(h)/5 + var(l)/5); df <- (var(h)/5+var(l)/5)^2/((var(h)/5)^2/4 + (var(l)/5)^2/4)
cat("welch se", se, "df", df, "mde", mde(se, df), "\n")
d <- h-l; cat("paired mde", mde(sd(d)/sqrt(5), 4), "\n")
cat("power noisy at 2.5:", pw(2.5, sd(a-b)/sqrt(5), 4), "\n")
a <- c(77.0, 74.0, 79.0, 75.0, 76.5); b <- c(75.0, 77.0, 75.0, 76.0, 75.5)
cat("seeds for 80% at 2.5:", ceiling(power.t.test(delta=2.5, sd=sd(a-b), power=.8, type="paired", strict=TRUE)$n), "\n")
cat("sd of the differences:", sd(a-b), "\n")
