// The MS-SSIM plane kernel, included once per instruction set with
// CARNET_KERNEL_NS naming the variant (see ms_ssim_kernel_variants.h).
// Everything here is plain loops over contiguous rows that the compiler
// vectorises; sums over a map are taken in a fixed order, so a result
// depends only on the inputs.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "losses/ms_ssim_kernel.h"
#include "losses/ms_ssim_kernel_variants.h"

namespace carnet::losses::kernel::CARNET_KERNEL_NS {
namespace {

using Index = int64_t;

Index Half(Index n) { return (n + 1) / 2; }  // avg_pool2d(2, 2, padding n % 2)

// out = avg_pool2d(in, kernel 2, stride 2, padding h%2 / w%2), padded zeros
// counted (divisor always 4), summed in torch's order.
void Pool(const float* __restrict in, Index h, Index w, float* __restrict out) {
  const Index ph = h % 2, pw = w % 2, ho = Half(h), wo = Half(w);
  for (Index o = 0; o < ho; ++o) {
    const Index r0 = 2 * o - ph;
    const float* row0 = r0 >= 0 ? in + r0 * w : nullptr;
    const float* row1 = in + (r0 + 1) * w;
    float* dst = out + o * wo;
    for (Index c = 0; c < wo; ++c) {
      const Index q0 = 2 * c - pw;
      float s = 0;
      if (row0 != nullptr) {
        if (q0 >= 0) s += row0[q0];
        s += row0[q0 + 1];
      }
      if (q0 >= 0) s += row1[q0];
      s += row1[q0 + 1];
      dst[c] = s / 4;
    }
  }
}

// out[j] = sum_s taps[s] in[j + s], j < n (valid correlation of one row).
void FilterRow(const float* __restrict in, const float* __restrict taps, int window, Index n,
               float* __restrict out) {
  const float t0 = taps[0];
  for (Index j = 0; j < n; ++j) out[j] = t0 * in[j];
  for (int s = 1; s < window; ++s) {
    const float t = taps[s];
    const float* src = in + s;
    for (Index j = 0; j < n; ++j) out[j] += t * src[j];
  }
}

// out[j + s] += taps[s] in[j] for j < n: the transpose of FilterRow; out has
// n + window - 1 entries and is overwritten.
void ScatterRow(const float* __restrict in, const float* __restrict taps, int window, Index n,
                float* __restrict out) {
  for (Index j = 0; j < n + window - 1; ++j) out[j] = 0;
  for (int s = 0; s < window; ++s) {
    const float t = taps[s];
    float* dst = out + s;
    for (Index j = 0; j < n; ++j) dst[j] += t * in[j];
  }
}

// Sum of a row in eight fixed lanes (vectorisable, order fixed).
double SumRow(const float* __restrict v, Index n) {
  float lanes[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  Index j = 0;
  for (; j + 8 <= n; j += 8) {
    for (int k = 0; k < 8; ++k) lanes[k] += v[j + k];
  }
  double sum = 0;
  for (; j < n; ++j) sum += v[j];
  for (int k = 0; k < 8; ++k) sum += lanes[k];
  return sum;
}

// The five statistics of rows x, y along H: v_z[j] = sum_k taps[k] z[k w + j]
// for z = x, y, x^2, y^2, xy, in one pass over the window's rows.
void VerticalStats(const float* __restrict x, const float* __restrict y, Index w,
                   const float* __restrict taps, int window, float* __restrict vx,
                   float* __restrict vy, float* __restrict vxx, float* __restrict vyy,
                   float* __restrict vxy) {
  {
    const float t = taps[0];
    for (Index j = 0; j < w; ++j) {
      const float a = x[j], b = y[j];
      vx[j] = t * a;
      vy[j] = t * b;
      vxx[j] = t * (a * a);
      vyy[j] = t * (b * b);
      vxy[j] = t * (a * b);
    }
  }
  for (int k = 1; k < window; ++k) {
    const float* __restrict xr = x + k * w;
    const float* __restrict yr = y + k * w;
    const float t = taps[k];
    for (Index j = 0; j < w; ++j) {
      const float a = xr[j], b = yr[j];
      vx[j] += t * a;
      vy[j] += t * b;
      vxx[j] += t * (a * a);
      vyy[j] += t * (b * b);
      vxy[j] += t * (a * b);
    }
  }
}

// Per pixel of a row of filtered statistics: the map's value (cs, or ssim
// when kSsim) and its derivatives with respect to mu_x, mu_y, E[x^2] (equal
// to that for E[y^2]) and E[xy].
template <bool kSsim>
void PixelTerms(const float* __restrict fx, const float* __restrict fy,
                const float* __restrict fxx, const float* __restrict fyy,
                const float* __restrict fxy, Index n, float c1, float c2,
                float* __restrict value, float* __restrict g_mx, float* __restrict g_my,
                float* __restrict g_ss, float* __restrict g_sxy) {
  for (Index j = 0; j < n; ++j) {
    const float mx = fx[j], my = fy[j];
    const float mxx = mx * mx, myy = my * my, mxy = mx * my;
    const float sxx = fxx[j] - mxx, syy = fyy[j] - myy, sxy = fxy[j] - mxy;
    const float num = 2 * sxy + c2, den = sxx + syy + c2;
    const float cs = num / den;
    const float inv = 1 / den;
    if (!kSsim) {
      value[j] = cs;
      g_sxy[j] = 2 * inv;
      g_ss[j] = -cs * inv;
      g_mx[j] = 2 * (mx * cs - my) * inv;
      g_my[j] = 2 * (my * cs - mx) * inv;
    } else {
      const float lden = mxx + myy + c1;
      const float lum = (2 * mxy + c1) / lden;
      const float linv = 1 / lden;
      value[j] = lum * cs;
      g_sxy[j] = 2 * lum * inv;
      g_ss[j] = -lum * cs * inv;
      g_mx[j] = 2 * lum * (mx * cs - my) * inv + 2 * cs * (my - lum * mx) * linv;
      g_my[j] = 2 * lum * (my * cs - mx) * inv + 2 * cs * (mx - lum * my) * linv;
    }
  }
}

struct Sweep {
  const KernelParams& params;
  Index h, w;                    // this level's input size
  const float* x;
  const float* y;
  float* dx;                     // d(sum of the map)/dx, or null
  float* dy;
  float* scratch;                // SweepScratchFloats(window, w)
};

// One level: returns the sum over the valid map of cs (kSsimLevel false) or
// ssim (true), and writes the gradient of that sum into dx / dy.
template <bool kSsimLevel>
double RunSweep(const Sweep& s) {
  const int win = s.params.window;
  const float* taps = s.params.taps;
  const float c1 = s.params.c1, c2 = s.params.c2;
  const Index h = s.h, w = s.w, ho = h - win + 1, wo = w - win + 1;
  const bool grad = s.dx != nullptr || s.dy != nullptr;

  float* const vert = s.scratch;           // 5 rows of w: x, y, xx, yy, xy filtered along H
  float* const filt = vert + 5 * w;        // 5 rows of wo: the five filtered statistics
  float* const value = filt + 5 * w;       // 1 row of wo: the map's value
  float* const coef = value + w;           // 4 rows of wo: d value / d(mu_x, mu_y, E[xx]=E[yy], E[xy])
  float* const ring = coef + 4 * w;        // 4 x win rows of w: coef rows scattered along W
  float* const unfilt = ring + 4 * win * w;  // 4 rows of w: coef scattered along H and W

  float* const vx = vert;
  float* const vy = vert + w;
  float* const vxx = vert + 2 * w;
  float* const vyy = vert + 3 * w;
  float* const vxy = vert + 4 * w;
  float* const fx = filt;
  float* const fy = filt + w;
  float* const fxx = filt + 2 * w;
  float* const fyy = filt + 3 * w;
  float* const fxy = filt + 4 * w;
  float* const g_mx = coef;
  float* const g_my = coef + w;
  float* const g_ss = coef + 2 * w;
  float* const g_sxy = coef + 3 * w;

  // Input row p of the gradient: gather the scattered rows of the output
  // rows that saw it (p - win + 1 .. p, within the map).
  auto finish_row = [&](Index p) {
    const int t_lo = p - (ho - 1) > 0 ? static_cast<int>(p - (ho - 1)) : 0;
    const int t_hi = p < win - 1 ? static_cast<int>(p) : win - 1;
    for (int k = 0; k < 4; ++k) {
      float* __restrict u = unfilt + k * w;
      for (Index q = 0; q < w; ++q) u[q] = 0;
      for (int t = t_lo; t <= t_hi; ++t) {
        const float tap = taps[t];
        const float* __restrict r = ring + (k * win + (p - t) % win) * w;
        for (Index q = 0; q < w; ++q) u[q] += tap * r[q];
      }
    }
    const float* __restrict u_mx = unfilt;
    const float* __restrict u_my = unfilt + w;
    const float* __restrict u_ss = unfilt + 2 * w;
    const float* __restrict u_sxy = unfilt + 3 * w;
    const float* __restrict xr = s.x + p * w;
    const float* __restrict yr = s.y + p * w;
    if (s.dx != nullptr) {
      float* __restrict d = s.dx + p * w;
      for (Index q = 0; q < w; ++q) d[q] = u_mx[q] + 2 * xr[q] * u_ss[q] + yr[q] * u_sxy[q];
    }
    if (s.dy != nullptr) {
      float* __restrict d = s.dy + p * w;
      for (Index q = 0; q < w; ++q) d[q] = u_my[q] + 2 * yr[q] * u_ss[q] + xr[q] * u_sxy[q];
    }
  };

  double total = 0;
  for (Index i = 0; i < ho; ++i) {
    // All five statistics along H in one pass over the window's rows.
    VerticalStats(s.x + i * w, s.y + i * w, w, taps, win, vx, vy, vxx, vyy, vxy);
    for (int k = 0; k < 5; ++k) FilterRow(vert + k * w, taps, win, wo, filt + k * w);

    PixelTerms<kSsimLevel>(fx, fy, fxx, fyy, fxy, wo, c1, c2, value, g_mx, g_my, g_ss, g_sxy);
    total += SumRow(value, wo);

    if (grad) {
      for (int k = 0; k < 4; ++k) {
        ScatterRow(coef + k * w, taps, win, wo, ring + (k * win + i % win) * w);
      }
      finish_row(i);
    }
  }
  if (grad) {
    for (Index p = ho; p < h; ++p) finish_row(p);
  }
  return total;
}

// d += k * d (k scalar) and, when `coarse` is given, the coarser level's
// gradient spread back through the 2x2 average pool (1/4 to each input).
void Combine(float* __restrict d, Index h, Index w, float k, const float* __restrict coarse) {
  if (coarse == nullptr) {
    for (Index i = 0; i < h * w; ++i) d[i] *= k;
    return;
  }
  const Index ph = h % 2, pw = w % 2, wc = Half(w);
  for (Index p = 0; p < h; ++p) {
    const float* __restrict src = coarse + ((p + ph) / 2) * wc;
    float* __restrict row = d + p * w;
    for (Index q = 0; q < w; ++q) row[q] = k * row[q] + 0.25f * src[(q + pw) / 2];
  }
}

}  // namespace

double PlaneScore(const KernelParams& params, const float* x, const float* y, int64_t h,
                  int64_t w, float* grad_x, float* grad_y, float* scratch) {
  const int levels = params.levels;
  const bool grad = grad_x != nullptr || grad_y != nullptr;
  Index hs[5], ws[5];
  const float* xs[5];
  const float* ys[5];
  float* dxs[5];
  float* dys[5];
  hs[0] = h;
  ws[0] = w;
  xs[0] = x;
  ys[0] = y;
  dxs[0] = grad_x;
  dys[0] = grad_y;
  float* free = scratch;
  for (int l = 1; l < levels; ++l) {
    hs[l] = Half(hs[l - 1]);
    ws[l] = Half(ws[l - 1]);
    const Index n = hs[l] * ws[l];
    float* px = free;
    float* py = free + n;
    dxs[l] = grad_x != nullptr ? free + 2 * n : nullptr;
    dys[l] = grad_y != nullptr ? free + 3 * n : nullptr;
    free += 4 * n;
    Pool(xs[l - 1], hs[l - 1], ws[l - 1], px);
    Pool(ys[l - 1], hs[l - 1], ws[l - 1], py);
    xs[l] = px;
    ys[l] = py;
  }

  // Level values: the mean cs (finer levels) or ssim (last level / SSIM).
  double v[5] = {};
  double pixels[5] = {};
  for (int l = 0; l < levels; ++l) {
    const Sweep sweep{params, hs[l], ws[l], xs[l], ys[l],
                      grad ? dxs[l] : nullptr, grad ? dys[l] : nullptr, free};
    const bool ssim_level = params.single_scale || l == levels - 1;
    const double sum = ssim_level ? RunSweep<true>(sweep) : RunSweep<false>(sweep);
    pixels[l] = static_cast<double>(hs[l] - params.window + 1) * (ws[l] - params.window + 1);
    v[l] = sum / pixels[l];
  }

  // score and d(score)/d(level value).
  double score = 0, dscore[5] = {};
  if (params.single_scale) {
    score = v[0];
    dscore[0] = 1;
  } else {
    double term[5] = {};
    score = 1;
    for (int l = 0; l < levels; ++l) {
      term[l] = v[l] > 0 ? std::pow(v[l], params.weights[l]) : 0.0;
      score *= term[l];
    }
    for (int l = 0; l < levels; ++l) {
      if (v[l] < params.pow_guard) {
        dscore[l] = 0;
        continue;
      }
      double others = 1;
      for (int j = 0; j < levels; ++j) {
        if (j != l) others *= term[j];
      }
      dscore[l] = params.weights[l] * std::pow(v[l], params.weights[l] - 1) * others;
    }
  }

  if (grad) {
    for (int l = levels - 1; l >= 0; --l) {
      const float k = static_cast<float>(dscore[l] / pixels[l]);
      const bool coarsest = l == levels - 1;
      if (dxs[l] != nullptr) Combine(dxs[l], hs[l], ws[l], k, coarsest ? nullptr : dxs[l + 1]);
      if (dys[l] != nullptr) Combine(dys[l], hs[l], ws[l], k, coarsest ? nullptr : dys[l + 1]);
    }
  }
  return score;
}

}  // namespace carnet::losses::kernel::CARNET_KERNEL_NS
