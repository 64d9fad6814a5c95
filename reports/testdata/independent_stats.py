#!/usr/bin/env python3
"""Independent recomputation of the values hard-coded in reports/stats_test.cc
and reports/verdict_test.cc (no R or numpy on this machine: plain Python).

It shares no code with reports/stats.cc: the t distribution is integrated
numerically from its density (Simpson's rule), not through the incomplete
beta continued fraction; quantiles are bisections on that integral; the
bootstrap is recomputed twice, once exactly over all n^n resamples (the
distribution the Monte Carlo bootstrap estimates) and once with the
documented Monte Carlo recipe (mt19937_64 seeded with DeriveSeed(seed,
"bootstrap_mean"), index = rng() % n, R type-7 quantiles), written here from
the algorithms' published definitions.

    python3 reports/testdata/independent_stats.py
"""
import itertools
import math

M64 = (1 << 64) - 1


def t_pdf(x, df):
    c = math.exp(math.lgamma((df + 1) / 2) - math.lgamma(df / 2)) / math.sqrt(df * math.pi)
    return c * (1 + x * x / df) ** (-(df + 1) / 2)


def t_cdf(t, df, steps=200000):
    # Simpson on [0, |t|]; F(t) = 1/2 +- integral.
    a = abs(t)
    if a == 0:
        return 0.5
    h = a / steps
    s = t_pdf(0, df) + t_pdf(a, df)
    for i in range(1, steps):
        s += (4 if i % 2 else 2) * t_pdf(i * h, df)
    area = s * h / 3
    return 0.5 + area if t > 0 else 0.5 - area


def t_quantile(q, df):
    lo, hi = -50.0, 50.0
    for _ in range(80):
        mid = (lo + hi) / 2
        if t_cdf(mid, df, 20000) < q:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def mean(v):
    return sum(v) / len(v)


def sd(v):
    m = mean(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))


def paired(a, b, alpha=0.05, margin=None):
    d = [x - y for x, y in zip(a, b)]
    n = len(d)
    diff, se, df = mean(d), sd(d) / math.sqrt(n), n - 1
    t = diff / se
    p = 2 * (1 - t_cdf(abs(t), df))
    q95, q90, q80 = t_quantile(1 - alpha / 2, df), t_quantile(1 - alpha, df), t_quantile(0.8, df)
    out = dict(diff=diff, se=se, t=t, df=df, p=p, ci95=(diff - q95 * se, diff + q95 * se),
               ci90=(diff - q90 * se, diff + q90 * se), mde80=(q95 + q80) * se)
    if margin is not None:
        p_lower = 1 - t_cdf((diff + margin) / se, df)
        p_upper = t_cdf((diff - margin) / se, df)
        out['tost_p'] = max(p_lower, p_upper)
        # H0 |diff| <= m against a difference beyond m on the estimate's side.
        out['beyond_p'] = 1 - t_cdf((diff - margin) / se, df) if diff >= 0 else t_cdf((diff + margin) / se, df)
    return out


def welch(a, b):
    va, vb = sd(a) ** 2 / len(a), sd(b) ** 2 / len(b)
    se = math.sqrt(va + vb)
    df = (va + vb) ** 2 / (va * va / (len(a) - 1) + vb * vb / (len(b) - 1))
    diff = mean(a) - mean(b)
    q95, q80 = t_quantile(0.975, df), t_quantile(0.8, df)
    return dict(diff=diff, se=se, df=df, t=diff / se, p=2 * (1 - t_cdf(abs(diff / se), df)),
                ci95=(diff - q95 * se, diff + q95 * se), mde80=(q95 + q80) * se)


def quantile7(sorted_v, q):
    pos = q * (len(sorted_v) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(sorted_v) - 1)
    return sorted_v[lo] + (pos - lo) * (sorted_v[hi] - sorted_v[lo])


def exact_bootstrap_ci(v, level=0.95):
    """Percentiles of the exact bootstrap distribution of the mean: every one
    of the n^n ordered resamples, equally likely."""
    means = sorted(mean(r) for r in itertools.product(v, repeat=len(v)))
    tail = (1 - level) / 2
    return quantile7(means, tail), quantile7(means, 1 - tail)


def mix_seed(x):
    x = (x + 0x9E3779B97F4A7C15) & M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M64
    return x ^ (x >> 31)


def derive_seed(seed, name):
    h = 0xCBF29CE484222325
    for c in name.encode():
        h = ((h ^ c) * 0x100000001B3) & M64
    return mix_seed(seed ^ h)


class MT19937_64:
    """Matsumoto & Nishimura's 64-bit Mersenne Twister (the std::mt19937_64 parameters)."""

    def __init__(self, seed):
        self.mt = [0] * 312
        self.mt[0] = seed & M64
        for i in range(1, 312):
            self.mt[i] = (6364136223846793005 * (self.mt[i - 1] ^ (self.mt[i - 1] >> 62)) + i) & M64
        self.i = 312

    def __call__(self):
        if self.i >= 312:
            for k in range(312):
                x = (self.mt[k] & 0xFFFFFFFF80000000) | (self.mt[(k + 1) % 312] & 0x7FFFFFFF)
                xa = x >> 1
                if x & 1:
                    xa ^= 0xB5026F5AA96619E9
                self.mt[k] = self.mt[(k + 156) % 312] ^ xa
            self.i = 0
        y = self.mt[self.i]
        self.i += 1
        y ^= (y >> 29) & 0x5555555555555555
        y ^= (y << 17) & 0x71D67FFFEDA60000
        y ^= (y << 37) & 0xFFF7EEE000000000
        y ^= y >> 43
        return y & M64


def mc_bootstrap_ci(v, seed, resamples=10000, level=0.95):
    rng = MT19937_64(derive_seed(seed, "bootstrap_mean"))
    n = len(v)
    means = []
    for _ in range(resamples):
        s = 0.0
        for _ in range(n):
            s += v[rng() % n]
        means.append(s / n)
    means.sort()
    tail = (1 - level) / 2
    return quantile7(means, tail), quantile7(means, 1 - tail)


def holm(p):
    k = len(p)
    order = sorted(range(k), key=lambda i: p[i])
    out, running = [0] * k, 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, p[i] * (k - rank)))
        out[i] = running
    return out


if __name__ == '__main__':
    # std::mt19937_64's standard check: the 10000th output of a default-seeded engine.
    rng = MT19937_64(5489)
    for _ in range(9999):
        rng()
    assert rng() == 9981545732273789042, 'mt19937_64 check value'

    a = [78.2, 75.9, 80.1, 77.4, 79.0]
    b = [71.5, 72.8, 70.9, 73.0, 71.2]
    print('paired a-b', paired(a, b))
    d = [x - y for x, y in zip(a, b)]
    print('  exact bootstrap of d', exact_bootstrap_ci(d))
    print('  mc bootstrap of d (seed 20221024)', mc_bootstrap_ci(d, 20221024))
    print('paired a-b, margin 2', paired(a, b, margin=2.0))
    print('welch a-b', welch(a, b))
    e_a = [76.3, 77.9, 75.2, 78.1, 76.6]
    e_b = [76.0, 78.4, 74.4, 78.0, 76.8]
    print('paired equivalence, margin 2', paired(e_a, e_b, margin=2.0))
    print('t quantiles', t_quantile(0.975, 4), t_quantile(0.95, 4), t_quantile(0.8, 4), t_quantile(0.975, 7.5))
    print('holm', holm([0.01, 0.04, 0.03, 0.005, 0.20]))
