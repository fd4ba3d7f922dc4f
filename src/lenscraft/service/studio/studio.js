// LensCraft studio: edit a shot, film it through the local service, look at it in the
// viewer. Everything comes from the server that served this page (no CDN, no network).
// The editor is built from the spec's JSON schema (GET /schema), so every field of the
// SCD (v2 segments, pace, amount, style, duration included) has a control without this
// file restating the vocabulary. The 3D views are the offline viewer's own code
// (/viewer/viewer.js), run once per take on the take's data (POST /view).

const $ = (id) => document.getElementById(id);
const SCENE_KEYS = ['subject', 'frames', 'fps'];
const S = {
  schema: null, defs: {}, classes: [],
  spec: { frames: 30, fps: 30, subject: { class: 'human', motion: 'static' } },
  take: null, takes: [], lastPrompt: '', lastKey: null, seq: 0, viewerSeq: 0, unhook: [], timer: 0,
};

// --- the service ----------------------------------------------------------------------

async function call(path, body, { file = false } = {}) {
  const init = body === undefined ? {} : {
    method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body),
  };
  const res = await fetch(path, init);
  if (!res.ok) {
    let msg = `${res.status} ${res.statusText}`;
    try { msg = (await res.json()).detail || msg; } catch (e) { /* not JSON */ }
    throw new Error(msg);
  }
  return file ? res : res.json();
}

function status(text, failed = false) {
  $('status').textContent = text;
  $('status').classList.toggle('failed', failed);
}

// --- the spec: edit, clean, show as JSON ----------------------------------------------------

const resolve = (s) => { while (s && s.$ref) s = S.defs[s.$ref.split('/').pop()]; return s || {}; };
const variants = (s) => { s = resolve(s); return (s.anyOf || [s]).map(resolve).filter((v) => v.type !== 'null'); };
const isEmpty = (v) => v === undefined || v === null || v === '' ||
  (typeof v === 'object' && !Array.isArray(v) && Object.keys(v).length === 0);

// Drop unset values and empty objects, so the service fills them with its defaults.
function clean(v) {
  if (Array.isArray(v)) return v.map(clean);
  if (v && typeof v === 'object') {
    const out = {};
    for (const [k, x] of Object.entries(v)) { const c = clean(x); if (!isEmpty(c)) out[k] = c; }
    return out;
  }
  return v;
}

function getAt(obj, path) { return path.reduce((o, k) => (o == null ? undefined : o[k]), obj); }
function setAt(obj, path, value) {
  let o = obj;
  for (const k of path.slice(0, -1)) { if (o[k] == null || typeof o[k] !== 'object') o[k] = {}; o = o[k]; }
  const last = path[path.length - 1];
  if (isEmpty(value)) { if (Array.isArray(o)) o[last] = {}; else delete o[last]; } else o[last] = value;
}

function showRaw() { $('raw').value = JSON.stringify(clean(S.spec), null, 2); $('raw-error').textContent = ''; }

function edited() { // a control changed: show the JSON, film again shortly
  showRaw();
  clearTimeout(S.timer);
  S.timer = setTimeout(() => film(), 250);
}

// --- the form, from the schema --------------------------------------------------------------

function label(name) { return name.replace(/_/g, ' ').replace(/([a-z])([A-Z])/g, '$1 $2'); }

function fieldRow(name, control) {
  const row = document.createElement('label');
  row.className = 'field';
  const span = document.createElement('span');
  span.textContent = label(name);
  span.title = name;
  row.append(span, control);
  return row;
}

function select(options, value, path, onPick) {
  const el = document.createElement('select');
  el.dataset.field = path.join('.');
  for (const o of ['', ...options]) {
    const opt = document.createElement('option');
    opt.value = o; opt.textContent = o === '' ? '—' : o;
    el.appendChild(opt);
  }
  if (value != null && typeof value !== 'string') { // set in the raw JSON (a list, numbers)
    const opt = document.createElement('option');
    opt.value = '__raw__'; opt.textContent = JSON.stringify(value);
    el.appendChild(opt);
    el.value = '__raw__';
  } else el.value = value || '';
  el.addEventListener('change', () => { if (el.value !== '__raw__') onPick(el.value || undefined); });
  return el;
}

function numberInput(value, path, integer, onSet) {
  const el = document.createElement('input');
  el.type = 'number'; el.step = integer ? '1' : 'any';
  el.dataset.field = path.join('.');
  el.value = typeof value === 'number' ? String(value) : '';
  el.addEventListener('change', () => onSet(el.value === '' ? undefined : Number(el.value)));
  return el;
}

// One control (or fieldset) for the value at `path` described by schema `s`.
function control(name, s, path) {
  const value = getAt(S.spec, path);
  const vs = variants(s);
  const put = (v) => { setAt(S.spec, path, v); edited(); };
  const enumV = vs.find((v) => v.enum);
  const listV = vs.find((v) => v.type === 'array' && v.items && resolve(v.items).enum);
  const objV = vs.find((v) => v.type === 'object' && v.properties);
  if (name === 'class' && S.classes.length) return fieldRow(name, select(S.classes, value, path, put));
  if (enumV) {
    const box = document.createElement('div');
    box.appendChild(fieldRow(name, select(enumV.enum, value, path, put)));
    if (listV) { // compound moves: several types at once
      const note = document.createElement('div');
      note.className = 'hint';
      const multi = document.createElement('select');
      multi.multiple = true; multi.size = 3; multi.dataset.field = `${path.join('.')}[]`;
      for (const o of resolve(listV.items).enum) {
        const opt = document.createElement('option');
        opt.value = o; opt.textContent = o;
        opt.selected = Array.isArray(value) && value.includes(o);
        multi.appendChild(opt);
      }
      multi.addEventListener('change', () => {
        const picked = [...multi.selectedOptions].map((o) => o.value);
        put(picked.length > 1 ? picked : picked[0]);
        render();
      });
      box.appendChild(fieldRow(`${name} (together)`, multi));
    }
    if (objV) { // numbers instead of a word: folded away until wanted
      const more = document.createElement('details');
      const sum = document.createElement('summary');
      sum.textContent = `${label(name)} in numbers`;
      more.append(sum, fieldset(`${name} in numbers`, objV, path));
      more.open = value != null && typeof value === 'object';
      box.appendChild(more);
    }
    return box;
  }
  if (objV) return fieldset(name, objV, path);
  const t = vs[0] || {};
  if (t.type === 'number' || t.type === 'integer') return fieldRow(name, numberInput(value, path, t.type === 'integer', put));
  if (t.type === 'boolean') {
    const el = document.createElement('input');
    el.type = 'checkbox'; el.dataset.field = path.join('.'); el.checked = !!value;
    el.addEventListener('change', () => put(el.checked || undefined));
    return fieldRow(name, el);
  }
  if (t.type === 'array' && t.prefixItems) { // a fixed-length vector (size, position, ...)
    const box = document.createElement('div');
    box.className = 'triple';
    const cur = Array.isArray(value) ? value : [];
    const inputs = t.prefixItems.map((_, k) => numberInput(cur[k], [...path, k], false, () => {
      const vals = inputs.map((el) => (el.value === '' ? NaN : Number(el.value)));
      put(vals.every(Number.isFinite) ? vals : undefined);
    }));
    box.append(...inputs);
    return fieldRow(name, box);
  }
  if (t.type === 'array' && t.items) return listEditor(name, resolve(t.items), path);
  const el = document.createElement('input');
  el.type = 'text'; el.dataset.field = path.join('.'); el.value = value == null ? '' : String(value);
  el.addEventListener('change', () => put(el.value || undefined));
  return fieldRow(name, el);
}

function fieldset(name, s, path) {
  const fs = document.createElement('fieldset');
  const lg = document.createElement('legend');
  lg.textContent = label(name);
  fs.appendChild(lg);
  for (const [key, sub] of Object.entries(resolve(s).properties || {})) fs.appendChild(control(key, sub, [...path, key]));
  return fs;
}

function listEditor(name, itemSchema, path) { // v2 segments: add, remove, edit each
  const fs = document.createElement('fieldset');
  const lg = document.createElement('legend');
  lg.textContent = label(name);
  fs.appendChild(lg);
  const items = Array.isArray(getAt(S.spec, path)) ? getAt(S.spec, path) : [];
  items.forEach((_, k) => {
    const one = fieldset(`${name.replace(/s$/, '')} ${k + 1}`, itemSchema, [...path, k]);
    const rm = document.createElement('button');
    rm.type = 'button'; rm.textContent = 'remove';
    rm.addEventListener('click', () => {
      items.splice(k, 1);
      setAt(S.spec, path, items.length ? items : undefined);
      render(); edited();
    });
    one.appendChild(rm);
    fs.appendChild(one);
  });
  const add = document.createElement('button');
  add.type = 'button'; add.textContent = `add ${name.replace(/s$/, '')}`; add.dataset.field = `${path.join('.')}+`;
  add.addEventListener('click', () => {
    // segments replace the v1 movement and final (the schema takes one or the other)
    if (path.length === 1 && path[0] === 'segments' && !items.length) {
      const first = { movement: S.spec.movement || {}, final: S.spec.final };
      delete S.spec.movement; delete S.spec.final;
      items.push(clean(first));
    } else items.push({});
    setAt(S.spec, path, items);
    render(); edited();
  });
  fs.appendChild(add);
  return fs;
}

function render() {
  const form = $('form');
  form.replaceChildren();
  const props = S.schema.properties;
  // the shot first, the scene (subject, frames, fps) after it
  const keys = Object.keys(props).sort((a, b) => SCENE_KEYS.includes(a) - SCENE_KEYS.includes(b));
  // a v2 shot's movement and final live in its segments (the schema takes one or the other)
  const v2 = Array.isArray(S.spec.segments) && S.spec.segments.length > 0;
  for (const key of keys) {
    if (v2 && (key === 'movement' || key === 'final')) continue;
    form.appendChild(control(key, props[key], [key]));
  }
  showRaw();
}

// --- filming ---------------------------------------------------------------------------

function scene(spec) {
  const out = {};
  for (const k of SCENE_KEYS) if (spec[k] !== undefined) out[k] = spec[k];
  return out;
}

async function film({ prompt = null } = {}) {
  clearTimeout(S.timer);
  const seq = ++S.seq;
  const engine = $('engine').value, seed = Number($('seed').value) || 0;
  const body = { spec: clean(prompt ? scene(S.spec) : S.spec), engine, seed };
  if (prompt) body.prompt = prompt;
  const key = JSON.stringify(body);
  if (key === S.lastKey) return; // the same request films the same shot: nothing to do
  S.lastKey = key;
  status(prompt ? 'reading the prompt and filming…' : 'filming…');
  const t0 = performance.now();
  try {
    const doc = await call('/shoot', body);
    if (seq !== S.seq) return; // a newer shot was asked for meanwhile
    if (prompt && doc.translation) {
      S.spec = { ...doc.translation.shot, ...scene(S.spec) };
      render();
    }
    const take = { n: S.takes.length + 1, spec: structuredClone(clean(S.spec)), prompt, engine, seed, doc,
                   ms: performance.now() - t0 };
    S.takes.push(take);
    await show(take);
  } catch (err) {
    S.lastKey = null;
    if (seq === S.seq) status(`could not film: ${err.message}`, true);
  }
}

async function show(take) {
  const data = await call('/view', take.doc);
  await mountViewer(data);
  S.take = take;
  const n = take.doc.camera.position.length;
  status(`take ${take.n} · ${n} frames · ${take.doc.fps} fps · ${take.doc.engine} · ${take.ms.toFixed(0)} ms`);
  listTakes();
}

function listTakes() {
  const ol = $('takes');
  ol.replaceChildren();
  for (const take of [...S.takes].reverse()) {
    const li = document.createElement('li');
    li.dataset.take = String(take.n);
    li.textContent = `${take.prompt ? `“${take.prompt}” · ` : ''}${shotWords(take.spec)} · ${take.engine}`;
    if (take === S.take) li.className = 'now';
    li.addEventListener('click', () => {
      S.spec = structuredClone(take.spec);
      S.lastKey = JSON.stringify({ spec: take.spec, engine: take.engine, seed: take.seed });
      render();
      show(take).catch((err) => status(`could not show take ${take.n}: ${err.message}`, true));
    });
    ol.appendChild(li);
  }
}

function shotWords(spec) {
  const setup = (s) => (s ? [s.shot_size, s.camera_angle, s.subject_view].filter(Boolean).join(' ') : '');
  const move = (m) => (m && m.type ? [].concat(m.type).join('+') : 'static');
  const beats = spec.segments || [{ movement: spec.movement, final: spec.final }];
  const words = beats.map((g) => [g.cut ? 'cut' : '', move(g.movement), g.final ? `→ ${setup(g.final)}` : '']
    .filter(Boolean).join(' '));
  return [setup(spec.initial), ...words].filter(Boolean).join(' · ');
}

// --- the viewer: its own code, run once per take ----------------------------------------

const nextFrame = () => new Promise((r) => requestAnimationFrame(() => r()));

async function mountViewer(data) {
  if (window.lenscraft && window.lenscraft.pause) window.lenscraft.pause();
  for (const undo of S.unhook.splice(0)) undo();
  await nextFrame(); // a render the old view had pending has run
  const host = $('viewer');
  for (const canvas of host.querySelectorAll('canvas')) { // free the old WebGL contexts now
    const gl = canvas.getContext('webgl2');
    const ext = gl && gl.getExtension('WEBGL_lose_context');
    if (ext) ext.loseContext();
  }
  host.replaceChildren($('viewer-template').content.cloneNode(true));
  let el = $('lenscraft-data');
  if (!el) {
    el = document.createElement('script');
    el.type = 'application/json'; el.id = 'lenscraft-data';
    document.body.appendChild(el);
  }
  el.textContent = JSON.stringify(data);
  // The viewer hooks keys and resizes onto the window; note them to unhook for the next take.
  const add = window.addEventListener, RO = window.ResizeObserver, hooks = [], observers = [];
  window.addEventListener = function (type, fn, opts) { hooks.push([type, fn, opts]); return add.call(window, type, fn, opts); };
  window.ResizeObserver = class extends RO { constructor(cb) { super(cb); observers.push(this); } };
  try {
    await import(`/viewer/viewer.js?take=${++S.viewerSeq}`);
  } finally {
    window.addEventListener = add;
    window.ResizeObserver = RO;
    S.unhook.push(() => {
      for (const [type, fn, opts] of hooks) window.removeEventListener(type, fn, opts);
      for (const o of observers) o.disconnect();
    });
  }
}

// --- files: export, spec download and upload ---------------------------------------------

function save(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

async function exportTake(fmt) {
  if (!S.take) { status('film a shot first', true); return; }
  try {
    const res = await call(`/export?format=${encodeURIComponent(fmt)}`, S.take.doc, { file: true });
    const m = /filename="([^"]+)"/.exec(res.headers.get('content-disposition') || '');
    save(await res.blob(), m ? m[1] : `shot.${fmt}`);
  } catch (err) { status(`could not export ${fmt}: ${err.message}`, true); }
}

function wire() {
  // Keys typed in the editor are the editor's: the viewer's shortcuts (space = play) listen
  // on the window, so they must not hear them.
  $('side').addEventListener('keydown', (e) => e.stopPropagation());
  $('prompt-form').addEventListener('submit', (e) => {
    e.preventDefault();
    const prompt = $('prompt').value.trim();
    if (prompt && prompt !== S.lastPrompt) {
      S.lastPrompt = prompt;
      readings(prompt);
      film({ prompt });
    } else film();
  });
  $('prompt').addEventListener('keydown', (e) => {
    if (e.key === 'Enter' && !e.shiftKey) { e.preventDefault(); $('prompt-form').requestSubmit(); }
  });
  $('engine').addEventListener('change', () => film());
  $('raw').addEventListener('input', () => {
    try {
      const v = JSON.parse($('raw').value);
      if (!v || typeof v !== 'object' || Array.isArray(v)) throw new Error('expected an object');
      S.spec = v;
      $('raw-error').textContent = '';
      const keep = $('raw').value;
      render();
      $('raw').value = keep;
      clearTimeout(S.timer);
      S.timer = setTimeout(() => film(), 400);
    } catch (err) { $('raw-error').textContent = `not a spec yet: ${err.message}`; }
  });
  $('download-spec').addEventListener('click', () =>
    save(new Blob([JSON.stringify(clean(S.spec), null, 2)], { type: 'application/json' }), 'spec.json'));
  $('upload-spec').addEventListener('change', async () => {
    const file = $('upload-spec').files[0];
    if (!file) return;
    try {
      const v = JSON.parse(await file.text());
      if (!v || typeof v !== 'object' || Array.isArray(v)) throw new Error('expected a JSON object');
      S.spec = v;
      render();
      film();
    } catch (err) { status(`${file.name}: ${err.message}`, true); }
    $('upload-spec').value = '';
  });
}

async function readings(prompt) {
  try {
    const { candidates } = await call('/translate', { prompt, top_k: 5 });
    const ol = $('readings');
    ol.replaceChildren();
    for (const c of candidates) {
      const li = document.createElement('li');
      li.textContent = `p ${c.probability.toFixed(2)} · ${shotWords(c.shot)}`;
      li.addEventListener('click', () => { S.spec = { ...c.shot, ...scene(S.spec) }; render(); film(); });
      ol.appendChild(li);
    }
    $('readings-box').hidden = false;
  } catch (err) { status(`could not read the prompt: ${err.message}`, true); }
}

async function main() {
  const info = await call('/schema');
  S.schema = info.spec; S.defs = info.spec.$defs || {}; S.classes = info.subject_classes;
  for (const name of info.engines) {
    const opt = document.createElement('option');
    opt.value = name; opt.textContent = name;
    $('engine').appendChild(opt);
  }
  for (const fmt of info.export_formats) {
    const b = document.createElement('button');
    b.type = 'button'; b.textContent = fmt; b.dataset.export = fmt;
    b.addEventListener('click', () => exportTake(fmt));
    $('exports').appendChild(b);
  }
  wire();
  render();
  status('ready: describe a shot, or edit the fields, and film');
  document.body.dataset.studio = 'ready';
}

main().catch((err) => status(`the studio could not start: ${err.message}`, true));
