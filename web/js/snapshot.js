// The paper's Fig. 1 from GET /api/jobs/{id}/snapshot: disks, wall disks, and the contact
// network as lines between centres whose width is proportional to the normal force.
// Periodic in x: disks and contacts that cross the seam are drawn on both sides.

const SIZE_COLORS = ['#f4d58d', '#bfd7b5', '#a3c4dc', '#e3b5a4']; // d = 1, 0.9, 0.8, 0.7
const WALL_COLOR = '#5b5f66';
const FORCE_COLOR = '#8b1e1e';
const ATTRACTIVE_COLOR = '#7b3fa0';
export const BACKGROUND = '#ffffff';

function sizeColor(d) {
  const k = Math.round((1 - d) / 0.1);
  return SIZE_COLORS[Math.max(0, Math.min(3, k))];
}

export function snapshotGeometry(snap) {
  const lx = snap.box.lx;
  const w = snap.walls;
  let ymin;
  let ymax;
  if (w) {
    ymin = w.y_bottom - w.diameter / 2;
    ymax = w.y_top + w.diameter / 2;
  } else {
    ymin = 0;
    ymax = snap.box.ly;
  }
  return { lx, ymin, ymax };
}

// Draws into the canvas (sized to its CSS box and the device pixel ratio); returns counts.
// opts.maxHeight: the most CSS pixels it may be tall (default 75 % of the window's height).
export function drawSnapshot(canvas, snap, opts = {}) {
  const { lx, ymin, ymax } = snapshotGeometry(snap);
  const p = snap.particles;
  const nb = p.x.length;
  const walls = snap.walls;
  const bottom = walls ? walls.bottom : { x: [], y: [] };
  const top = walls ? walls.top : { x: [], y: [] };
  const nw = bottom.x.length;
  const contacts = snap.contacts || [];

  // Layout: as wide as the container, at most maxHeight tall.
  const parentWidth = Math.max(200, (canvas.parentElement?.clientWidth || 900) - 2);
  const maxHeight = opts.maxHeight ?? Math.max(200, Math.floor(window.innerHeight * 0.75));
  const aspect = (ymax - ymin) / lx;
  let cssW = Math.min(parentWidth, 1100);
  let cssH = cssW * aspect;
  if (cssH > maxHeight) {
    cssH = maxHeight;
    cssW = cssH / aspect;
  }
  const dpr = window.devicePixelRatio || 1;
  canvas.style.width = `${Math.round(cssW)}px`;
  canvas.style.height = `${Math.round(cssH)}px`;
  canvas.width = Math.round(cssW * dpr);
  canvas.height = Math.round(cssH * dpr);
  const ctx = canvas.getContext('2d');
  const scale = (canvas.width) / lx;
  const X = (x) => x * scale;
  const Y = (y) => canvas.height - (y - ymin) * scale;

  ctx.fillStyle = BACKGROUND;
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.save();
  ctx.beginPath();
  ctx.rect(0, 0, canvas.width, canvas.height);
  ctx.clip();

  const disk = (x, y, d, fill, stroke) => {
    for (const shift of [0, -lx, lx]) {
      const cx = x + shift;
      if (cx + d / 2 < 0 || cx - d / 2 > lx) continue;
      ctx.beginPath();
      ctx.arc(X(cx), Y(y), (d / 2) * scale, 0, 2 * Math.PI);
      ctx.fillStyle = fill;
      ctx.fill();
      ctx.lineWidth = Math.max(0.5, 0.02 * scale);
      ctx.strokeStyle = stroke;
      ctx.stroke();
    }
  };
  for (let i = 0; i < nb; ++i) disk(p.x[i], p.y[i], p.diameter[i], sizeColor(p.diameter[i]), '#8a8a8a');
  if (walls) {
    for (let k = 0; k < nw; ++k) disk(bottom.x[k], bottom.y[k], walls.diameter, WALL_COLOR, '#33363a');
    for (let k = 0; k < top.x.length; ++k) disk(top.x[k], top.y[k], walls.diameter, WALL_COLOR, '#33363a');
  }

  // Contacts: engine indices, bulk first, then the bottom row, then the top row.
  const at = (idx) => {
    if (idx < nb) return [p.x[idx], p.y[idx]];
    const w = idx - nb;
    if (w < nw) return [bottom.x[w], bottom.y[w]];
    return [top.x[w - nw], top.y[w - nw]];
  };
  let maxForce = 0;
  for (const c of contacts) maxForce = Math.max(maxForce, Math.abs(c.normal));
  const dMin = nb ? p.diameter.reduce((m, d) => Math.min(m, d), Infinity) : 1;
  const maxWidth = 0.22 * dMin * scale;
  let wallContacts = 0;
  let sliding = 0;
  let negative = 0;
  ctx.lineCap = 'round';
  for (const c of contacts) {
    const a = at(c.i);
    const b = at(c.j);
    if (!a || !b || a[0] === undefined || b[0] === undefined) continue;
    if (c.wall) wallContacts++;
    if (c.sliding) sliding++;
    if (c.normal < 0) negative++;
    let dx = b[0] - a[0];
    dx -= lx * Math.round(dx / lx);
    const dy = b[1] - a[1];
    const width = maxForce > 0 ? Math.max(0.5, (maxWidth * Math.abs(c.normal)) / maxForce) : 1;
    ctx.lineWidth = width;
    ctx.strokeStyle = c.normal < 0 ? ATTRACTIVE_COLOR : FORCE_COLOR;
    // The segment from a, and its periodic image from b, so a seam-crossing contact shows on both sides.
    ctx.beginPath();
    ctx.moveTo(X(a[0]), Y(a[1]));
    ctx.lineTo(X(a[0] + dx), Y(a[1] + dy));
    if (a[0] + dx < 0 || a[0] + dx > lx) {
      ctx.moveTo(X(b[0]), Y(b[1]));
      ctx.lineTo(X(b[0] - dx), Y(b[1] - dy));
    }
    ctx.stroke();
  }
  ctx.restore();

  // Coordination: contacts per bulk disk (each contact touches two disks, or one with a wall).
  const bulkEnds = contacts.reduce((s, c) => s + (c.i < nb ? 1 : 0) + (c.j < nb ? 1 : 0), 0);
  const stats = {
    disks: nb,
    wallDisks: nw + top.x.length,
    contacts: contacts.length,
    wallContacts,
    sliding,
    negative,
    maxForce,
    z: nb ? bulkEnds / nb : 0,
  };
  canvas.dataset.disks = String(stats.disks);
  canvas.dataset.wallDisks = String(stats.wallDisks);
  canvas.dataset.contacts = String(stats.contacts);
  canvas.dataset.rendered = 'true';
  return stats;
}
