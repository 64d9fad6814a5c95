# Independent values for reports/stats_test.cc (TostPower, SeedsForTostPower):
# the exact power of TOST at level alpha by R's integrate() over the estimated
# standard error's distribution, and a seeded simulation of the test itself as
# a check on that formula. Run: Rscript reports/testdata/independent_tost_power.R
# (Debian: apt-get install r-base-core); its output is written into the test.
options(digits = 15)
tost_power <- function(delta, margin, se, df, alpha = 0.05) {
  t <- qt(1 - alpha, df)
  f <- function(u) {
    w <- pmax(margin - t * se * u, 0)
    (pnorm((w - delta) / se) - pnorm((-w - delta) / se)) * dchisq(df * u^2, df) * 2 * df * u
  }
  integrate(f, 0, margin / (t * se), rel.tol = 1e-12, abs.tol = 1e-14)$value
}
simulate <- function(delta, margin, se, df, alpha = 0.05, n = 2e6) {
  set.seed(20221024)
  d <- rnorm(n, delta, se); s <- se * sqrt(rchisq(n, df) / df)
  mean(abs(d) < margin - qt(1 - alpha, df) * s)
}
for (a in list(c(0, 2, 0.787, 4), c(0.5, 2, 0.5, 9), c(0, 1, 0.4, 2.5), c(0, 2, 1.5, 2), c(-1, 2, 0.3, 30))) {
  cat("power", a, tost_power(a[1], a[2], a[3], a[4]), "simulated", simulate(a[1], a[2], a[3], a[4]), "\n")
}
seeds <- function(margin, sd, two = FALSE) {
  for (n in 2:1000) if (tost_power(0, margin, sd / sqrt(n), if (two) 2 * (n - 1) else n - 1) >= 0.8) return(n)
}
for (a in list(c(2, 1.76), c(1, 1), c(2, 3))) cat("seeds", a, seeds(a[1], a[2]), "two samples", seeds(a[1], a[2], TRUE), "\n")
# reports/power_plan_test.cc's noisy pairs, margin 2.
a <- c(77.0, 74.0, 79.0, 75.0, 76.5); b <- c(75.0, 77.0, 75.0, 76.0, 75.5)
cat("noisy pairs: power", tost_power(0, 2, sd(a - b) / sqrt(5), 4), "seeds", seeds(2, sd(a - b)), "\n")
# The narrowest margin TOST shows with 80% power at no true difference.
narrowest <- function(se, df) uniroot(function(m) tost_power(0, m, se, df) - 0.8, c(1e-6 * se, 100 * se), tol = 1e-12)$root
for (x in list(c(1, 4), c(0.787, 4), c(0.5, 9))) cat("narrowest margin", x, narrowest(x[1], x[2]), "\n")
cat("noisy pairs: narrowest margin at 5 seeds", narrowest(sd(a - b) / sqrt(5), 4), "\n")
