// The coordinate pass of ground_raster.cpp, included there once per instruction-set level (a namespace
// and a `#pragma GCC target` around each inclusion): no includes, nothing but this function.
// Eight pixels at a time (GCC/Clang vector extensions): ground point, mip level, wrapped fixed-point
// texel position (idx = -1 where the ray misses the ground quad), and the detail texel.
void coordinate_row(const RowJob& j) {
  int32_t* __restrict idx = j.idx;
  int32_t* __restrict fxy = j.fxy;
  int32_t* __restrict didx = j.didx;
  const float g0 = j.g0, g1 = j.g1, g2 = j.g2, zr = j.zr, zs = j.zs;
  const float h00 = j.h00, h01 = j.h01, h10 = j.h10, h11 = j.h11, h20 = j.h20, h21 = j.h21;
  const float sx = j.sx, sy = j.sy, ex0 = j.ex0, ny0 = j.ny0, ext = j.ext, offx = j.offx, offy = j.offy;
  const int w0 = j.w0, h0 = j.h0, stride = j.stride, max_level = j.max_level, mirror = j.mirror;
  const float dscale = j.dscale, doff = j.doff, drho = j.drho;
  const int dw0 = j.dw0, dh0 = j.dh0, dstride = j.dstride, dmax_level = j.dmax_level;
  const int W = j.width;
  const uint32_t* __restrict row = j.row;
  for (int u0 = 0; u0 < W; u0 += kLanes) {
    // Eight pixels that objects cover (alpha 255) show no ground: the shading skips them whatever their
    // index, so their coordinates are not needed (a partial last group is always computed).
    if (u0 + kLanes <= W) {
      uint32_t all = 0xFF000000u;
      for (int k = 0; k < kLanes; ++k) all &= row[u0 + k];
      if ((all >> 24) != 0) continue;
    }
    const f8 fu = kLane + static_cast<float>(u0);
    const f8 w = g2 + fu * h20;
    const f8 zn = zr + fu * zs;
    const f8 inv = 1.0f / w;
    const f8 n = (g0 + fu * h00) * inv, e = (g1 + fu * h10) * inv;
    // In front of the camera, inside the depth range and the ground's extent.
    const i8 valid = (w > 0.0f) & (zn >= -1.0f) & (zn <= 1.0f) & (n <= ext) & (n >= -ext) & (e <= ext) & (e >= -ext);
    // Texel-space derivatives along u and v: d(a / w) = (da - (a / w) dw) / w.
    const f8 dxu = (h10 - e * h20) * inv * sx, dyu = (h00 - n * h20) * inv * sy;
    const f8 dxv = (h11 - e * h21) * inv * sx, dyv = (h01 - n * h21) * inv * sy;
    const f8 ru = dxu * dxu + dyu * dyu, rv = dxv * dxv + dyv * dyv;
    const f8 rho2 = ru > rv ? ru : rv;
    // Nearest level floor(log2(rho) + 0.5) (spec eq. 8.7, section 8.14.3): floor(k / 2) for 2 rho^2 in [2^k, 2^(k+1)).
    const f8 rho2x2 = 2.0f * rho2;
    SKYTRACK_BITCAST(i8, rho_bits, rho2x2);
    const i8 k = ((rho_bits >> 23) & 0xFF) - 127;
    i8 L = k >> 1;
    L = L < 0 ? 0 : L;
    L = L > max_level ? max_level : L;
    const i8 scale_bits = (127 - L) << 23;
    SKYTRACK_BITCAST(f8, scale, scale_bits);  // 2^-L
    const i8 wl = w0 >> L, hl = h0 >> L;  // the level's size
    // Continuous level-L texel coordinates (plus whole periods, so positive), 7 fractional bits.
    const f8 cxf = ((e - ex0) * sx + offx) * scale * 128.0f, cyf = ((ny0 - n) * sy + offy) * scale * 128.0f;
    const i8 cx = __builtin_convertvector(valid ? cxf : 0.0f, i8), cy = __builtin_convertvector(valid ? cyf : 0.0f, i8);
    // Wrap (section 8.14.2): repeat folds into [0, size), mirrored repeat into [0, size]; the taps then sit
    // at c - 1/2, from texel -1 to texel size (the padding).
    const i8 pw = wl << 7, ph = hl << 7;
    i8 rx = cx & ((pw << mirror) - 1), ry = cy & ((ph << mirror) - 1);
    if (mirror) {  // repeat: rx < pw already
      rx = rx < 2 * pw - rx ? rx : 2 * pw - rx;
      ry = ry < 2 * ph - ry ? ry : 2 * ph - ry;
    }
    rx -= 64;
    ry -= 64;
    const i8 ox = L == 0 ? 1 : w0 + 3, oy = L == 0 ? 1 : h0 - 2 * hl + 2 * L - 1;
    const i8 id = valid ? (oy + (ry >> 7)) * stride + ox + (rx >> 7) : -1;
    const i8 f = (rx & 0x7F) | ((ry & 0x7F) << 16);
    std::memcpy(idx + u0, &id, sizeof id);
    std::memcpy(fxy + u0, &f, sizeof f);
    if (didx == nullptr) continue;
    // Detail: nearest texel of the nearest level (repeat wrap), its level from the same footprint.
    const f8 drho2x2 = rho2x2 * drho;
    SKYTRACK_BITCAST(i8, drho_bits, drho2x2);
    i8 dL = ((((drho_bits >> 23) & 0xFF) - 127) >> 1);
    dL = dL < 0 ? 0 : dL;
    dL = dL > dmax_level ? dmax_level : dL;
    const i8 dscale_bits = (127 - dL) << 23;
    SKYTRACK_BITCAST(f8, dlevel_scale, dscale_bits);
    const i8 dwl = dw0 >> dL, dhl = dh0 >> dL;
    const f8 dxf = (e * dscale + doff) * dlevel_scale, dyf = (-n * dscale + doff) * dlevel_scale;
    const i8 dx = __builtin_convertvector(valid ? dxf : 0.0f, i8) & (dwl - 1);
    const i8 dy = __builtin_convertvector(valid ? dyf : 0.0f, i8) & (dhl - 1);
    const i8 dox = dL == 0 ? 1 : dw0 + 3, doy = dL == 0 ? 1 : dh0 - 2 * dhl + 2 * dL - 1;
    const i8 did = valid ? (doy + dy) * dstride + dox + dx : -1;
    std::memcpy(didx + u0, &did, sizeof did);
  }
}
