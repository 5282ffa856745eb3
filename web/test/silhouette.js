// Coarse silhouette check of a viewer screenshot (in the page): which cells of a grid show
// the mesh, against which cells the mesh's triangles cover when projected with the viewer's
// own matrix (an independent software rasterization of the decoded level).
const CELL = 10;  // pixels per grid cell side

function inTriangle(px, py, a, b, c) {
  const d1 = (px - b[0]) * (a[1] - b[1]) - (a[0] - b[0]) * (py - b[1]);
  const d2 = (px - c[0]) * (b[1] - c[1]) - (b[0] - c[0]) * (py - c[1]);
  const d3 = (px - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (py - a[1]);
  return !((d1 < 0 || d2 < 0 || d3 < 0) && (d1 > 0 || d2 > 0 || d3 > 0));
}

// Cells (cell centres) covered by the triangles, projected with the column-major mvp.
export function expectedMask(positions, indices, mvp, width, height) {
  const gw = Math.floor(width / CELL), gh = Math.floor(height / CELL), mask = new Uint8Array(gw * gh);
  const n = positions.length / 3, px = new Float64Array(2 * n);
  for (let i = 0; i < n; ++i) {
    const x = positions[3 * i], y = positions[3 * i + 1], z = positions[3 * i + 2];
    const cx = mvp[0] * x + mvp[4] * y + mvp[8] * z + mvp[12];
    const cy = mvp[1] * x + mvp[5] * y + mvp[9] * z + mvp[13];
    const cw = mvp[3] * x + mvp[7] * y + mvp[11] * z + mvp[15];
    px[2 * i] = ((cx / cw + 1) / 2) * width;
    px[2 * i + 1] = ((1 - cy / cw) / 2) * height;
  }
  for (let t = 0; t < indices.length; t += 3) {
    const a = [px[2 * indices[t]], px[2 * indices[t] + 1]], b = [px[2 * indices[t + 1]], px[2 * indices[t + 1] + 1]];
    const c = [px[2 * indices[t + 2]], px[2 * indices[t + 2] + 1]];
    const x0 = Math.max(0, Math.floor(Math.min(a[0], b[0], c[0]) / CELL - 0.5)), x1 = Math.min(gw - 1, Math.ceil(Math.max(a[0], b[0], c[0]) / CELL));
    const y0 = Math.max(0, Math.floor(Math.min(a[1], b[1], c[1]) / CELL - 0.5)), y1 = Math.min(gh - 1, Math.ceil(Math.max(a[1], b[1], c[1]) / CELL));
    for (let gy = y0; gy <= y1; ++gy)
      for (let gx = x0; gx <= x1; ++gx)
        if (!mask[gy * gw + gx] && inTriangle((gx + 0.5) * CELL, (gy + 0.5) * CELL, a, b, c)) mask[gy * gw + gx] = 1;
  }
  return { mask, gw, gh };
}

// Cells whose centre pixel in the PNG differs from the background colour.
export async function screenshotMask(pngBase64, background) {
  const blob = await (await fetch(`data:image/png;base64,${pngBase64}`)).blob();
  const img = await createImageBitmap(blob);
  const canvas = new OffscreenCanvas(img.width, img.height), ctx = canvas.getContext('2d');
  ctx.drawImage(img, 0, 0);
  const { data } = ctx.getImageData(0, 0, img.width, img.height);
  const gw = Math.floor(img.width / CELL), gh = Math.floor(img.height / CELL), mask = new Uint8Array(gw * gh);
  const bg = background.map((c) => Math.round(c * 255));
  for (let gy = 0; gy < gh; ++gy)
    for (let gx = 0; gx < gw; ++gx) {
      const o = 4 * (Math.floor((gy + 0.5) * CELL) * img.width + Math.floor((gx + 0.5) * CELL));
      const diff = Math.abs(data[o] - bg[0]) + Math.abs(data[o + 1] - bg[1]) + Math.abs(data[o + 2] - bg[2]);
      mask[gy * gw + gx] = diff > 30 ? 1 : 0;
    }
  return { mask, gw, gh, width: img.width, height: img.height };
}

// Agreement of the two masks outside the given page rectangles (overlay, hint text).
export function compareMasks(shot, want, exclude) {
  let agree = 0, total = 0, shotOn = 0, wantOn = 0, both = 0;
  for (let gy = 0; gy < shot.gh; ++gy)
    for (let gx = 0; gx < shot.gw; ++gx) {
      const x = (gx + 0.5) * CELL, y = (gy + 0.5) * CELL;
      if (exclude.some((r) => x >= r.left - CELL && x <= r.right + CELL && y >= r.top - CELL && y <= r.bottom + CELL)) continue;
      const s = shot.mask[gy * shot.gw + gx], w = want.mask[gy * want.gw + gx];
      ++total;
      agree += s === w;
      shotOn += s;
      wantOn += w;
      both += s & w;
    }
  return { cells: total, agreement: agree / total, shotOn, wantOn, iou: both / Math.max(1, shotOn + wantOn - both) };
}
