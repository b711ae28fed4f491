// pcprint studio page: the form from the spec's JSON Schema, the live response (an SVG Bode
// plot drawn here: a log axis, two curves and a band are a few lines, and SVG elements
// carry their values for tests), the live verified part (three.js), the findings at their
// fields, the outputs. Every number comes from the server, which calls pcprint.api.
performance.mark('studio:script');  // (the page's timeline, for bench/bench_studio.py)
// three.js (700 kB: seconds of the page's main thread to compile and run on a loaded
// machine) is loaded once the first curve is drawn, while the server builds the first part
// (which the 3D view awaits it for): a static import would hold this whole script, and so
// the first curve, until three.js is fetched and run. The view is then made ready in the
// page's idle time (prepareView), so neither the first curve nor a first field change waits
// for it
let THREE, OrbitControls, STLLoader, threeAsked = null, viewAsked = null;
function loadThree() {
  threeAsked = threeAsked || Promise.all([import('three'), import('/static/vendor/OrbitControls.js'),
    import('/static/vendor/STLLoader.js')]).then(([three, orbit, stl]) => {
    THREE = three; OrbitControls = orbit.OrbitControls; STLLoader = stl.STLLoader;
  });
  return threeAsked;
}
// f run when the page is next idle (at the latest after timeoutMs): one step of work that
// can wait yields to a user's input and to the answers being drawn
function whenIdle(f, timeoutMs = 1000) {
  return new Promise((resolve, reject) => {
    const run = () => { try { resolve(f()); } catch (err) { reject(err); } };
    if (window.requestIdleCallback) window.requestIdleCallback(run, { timeout: timeoutMs });
    else setTimeout(run, 0);
  });
}

// the 3D view made ready before the first part comes, one idle step at a time: three.js's
// modules, then the WebGL context and its scene, then the materials' shaders compiled (in
// the GPU process, while the page goes on: KHR_parallel_shader_compile where the browser has
// it). The first part then only adds its meshes.
function prepareView() {
  viewAsked = viewAsked || loadThree().then(() => whenIdle(() => { if (!V.renderer) initView(); }))
    .then(() => whenIdle(() => warmShaders())).then(() => {
      document.body.dataset.viewReady = '1'; performance.mark('studio:view-ready');
    });
  return viewAsked;
}
const $ = (id) => document.getElementById(id);
const CAVITY_COLOUR = 0x0096ff;
// fields the form does not show as inputs: the version, the layers (a table), the resin
// (a choice), the expectations and the catalogue text
const SKIP = new Set(['pcprint', 'layers', 'resin', 'expect', 'meta']);
// the values a choice field starts from when switched on and never seen set (the library
// presets' ties: 8 per ring, 3 rings, 0.8 mm; presets/5layer.yaml says why)
const CHOICE_START = { ties: { per_ring: 8, rings: 3, diameter_mm: 0.8 } };

const S = {
  tab: Math.random().toString(36).slice(2, 12),
  seq: 0,
  source: null,
  overrides: new Map(),   // path -> YAML text, in the order set (the CLI's --set)
  spec: null,             // the last good design's resolved spec
  curve: null, previous: null, overlay: null,
  responseCtl: null, buildCtl: null, buildTimer: null, intervalCtl: null, intervalTimer: null,
  interval: null,         // the corner's 95 % interval under resin and printer uncertainty
  schema: null, resins: [], presets: [],
  lastGood: null,
  remembered: {},         // choice field -> its last mapping seen (restored when switched back on)
  locked: false,
  responses: 0, builds: 0,
};
window.studio = S;

async function api(path, body, signal) {
  const init = body === undefined ? { signal } : {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body), signal };
  return answerOf(await fetch(path, init));
}

// a server's answer: its JSON (or bytes), or an Error with its message lines
async function answerOf(r) {
  const ct = r.headers.get('content-type') || '';
  const data = ct.includes('json') ? await r.json() : await r.arrayBuffer();
  if (!r.ok) { const e = new Error((data.error || ['HTTP ' + r.status]).join('\n')); e.data = data; throw e; }
  return data;
}

function state() {
  return { source: S.source, overrides: [...S.overrides].map(([p, v]) => `${p}=${v}`), tab: S.tab, seq: S.seq };
}

// a field's name as the page shows it: layers.0.gap_mm is "layer 1 gap_mm" (the table's row)
function fieldName(path) {
  const m = /^layers\.(\d+)\.(\w+)$/.exec(path);
  return m ? `layer ${Number(m[1]) + 1} ${m[2]}` : path;
}

// a server line in the page's terms: the CLI's "--set PATH=VALUE: PATH: ..." (the page's
// changes are the CLI's --set) reads "PATH = VALUE: ..."
function pageTerms(line) {
  return line.replace(/^(Error: )?--set ([^=\s]+)=(.*?): \2: /, (_, e, p, v) => `${e || ''}${fieldName(p)} = ${v}: `)
    .replace(/^(Error: )?--set ([^=\s]+)=(.*?): /, (_, e, p, v) => `${e || ''}${fieldName(p)} = ${v}: `);
}

function showError(err) {
  const box = $('error');
  document.querySelectorAll('.field-error-line').forEach((e) => e.remove());
  clearLayerNotes('field-error-line');
  if (!err) { box.hidden = true; box.textContent = ''; return; }
  box.hidden = false;
  const lines = (err.data && err.data.error) || [err.message];
  box.textContent = lines.map(pageTerms).join('\n');
  box.dataset.cli = lines.join('\n');  // the CLI's own words, as the server sent them
  const paths = (err.data && err.data.paths) || [];
  paths.forEach((p, i) => {
    const el = fieldFor(p);
    if (!el) return;
    const d = document.createElement('div');
    d.className = 'finding error field-error-line';
    d.textContent = pageTerms(lines[i] || lines[0]);
    attachNote(el, d, 'error');
  });
}

// a note at its field; a cell of the layers table gets a numbered marker, and the note goes
// below the table (in the cell it would stretch the table's rows)
function attachNote(el, note, sev) {
  if (el.tagName !== 'TD') { el.appendChild(note); el.classList.add(sev); return; }
  const notes = $('layer-notes');
  const n = notes.children.length + 1;
  const mark = document.createElement('sup'); mark.className = `marker ${sev} ${note.className.includes('field-error-line') ? 'field-error-line' : 'field-finding'}`;
  mark.textContent = String(n); mark.title = note.textContent;
  el.appendChild(mark); el.classList.add(sev);
  note.dataset.marker = String(n);
  note.prepend(`${n}: `);
  notes.appendChild(note);
}

function clearLayerNotes(cls) {
  const notes = $('layer-notes');
  if (!notes) return;
  notes.querySelectorAll(`.${cls}`).forEach((e) => e.remove());
  document.querySelectorAll(`#layers-box sup.${cls}`).forEach((e) => e.remove());
}

// ---- the form --------------------------------------------------------------------------
function get(obj, path) {
  return path.split('.').reduce((o, k) => (o == null ? undefined : o[k]), obj);
}

function typeOf(s) {
  if (s.enum) return 'enum';
  if (Array.isArray(s.type)) return 'text';
  return s.type || (s.oneOf ? 'text' : 'text');
}

function inputFor(path, s) {
  const t = typeOf(s);
  let el;
  if (t === 'enum') {
    el = document.createElement('select');
    for (const v of s.enum) { const o = document.createElement('option'); o.value = o.textContent = v; el.appendChild(o); }
  } else if (t === 'boolean') {
    el = document.createElement('input'); el.type = 'checkbox';
  } else if (t === 'number' || t === 'integer') {
    el = document.createElement('input'); el.type = 'number'; el.step = 'any';
    if (s.minimum !== undefined) el.min = s.minimum;
    if (s.maximum !== undefined) el.max = s.maximum;
  } else {
    el = document.createElement('input'); el.type = 'text';
  }
  el.name = path; el.dataset.kind = t;
  el.addEventListener('change', () => {
    let v = t === 'boolean' ? String(el.checked) : el.value;
    if (t === 'text' || t === 'string') v = v.trim();
    setOverride(path, v);
  });
  return el;
}

function rangeText(s) {
  const lo = s.exclusiveMinimum !== undefined ? `> ${s.exclusiveMinimum}` : s.minimum !== undefined ? `>= ${s.minimum}` : null;
  const hi = s.exclusiveMaximum !== undefined ? `< ${s.exclusiveMaximum}` : s.maximum !== undefined ? `<= ${s.maximum}` : null;
  return [lo, hi].filter(Boolean).join(', ');
}

function fieldRow(path, s, key) {
  const div = document.createElement('div');
  div.className = 'field'; div.dataset.path = path;
  const label = document.createElement('label');
  const name = document.createElement('span');
  name.textContent = key;
  name.title = s.description || '';
  const unit = document.createElement('span'); unit.className = 'unit'; unit.textContent = s['x-unit'] || '';
  label.append(name, inputFor(path, s), unit);
  const hint = document.createElement('span'); hint.className = 'hint';
  const bits = [];
  const r = rangeText(s); if (r) bits.push(r);
  if (s.default !== undefined) bits.push(`default ${JSON.stringify(s.default)}`);
  if (s.description) bits.push(s.description);
  hint.textContent = bits.join('; ');
  div.append(label, hint);
  return div;
}

// a field that is either a word or a mapping of its own fields (ties: "none" or the ties'
// per_ring, rings, diameter_mm, stagger_deg): a choice, then the mapping's fields as rows
// with their units, ranges and help, as every other field has
function choiceFieldset(path, s, key) {
  const obj = s.oneOf.find((o) => o.type === 'object' && o.properties);
  const words = s.oneOf.filter((o) => o.const !== undefined).map((o) => o.const);
  const fs = document.createElement('fieldset');
  fs.className = 'field choice'; fs.dataset.path = path;
  const lg = document.createElement('legend'); lg.textContent = key; lg.title = s.description || '';
  const sel = document.createElement('select'); sel.name = `${path}:choice`; sel.dataset.kind = 'choice';
  for (const w of [...words, 'set']) {
    const o = document.createElement('option'); o.value = w; o.textContent = w === 'set' ? 'these values' : w;
    sel.appendChild(o);
  }
  sel.addEventListener('change', () => {
    if (sel.value !== 'set') { setOverride(path, sel.value); return; }
    const v = S.remembered[path] || {};
    const parts = Object.entries(obj.properties).map(([k, ps]) => {
      const x = v[k] !== undefined ? v[k] : ps.default !== undefined ? ps.default : (CHOICE_START[path] || {})[k];
      return x === undefined ? null : `${k}: ${yamlText(x)}`;
    }).filter(Boolean);
    setOverride(path, `{${parts.join(', ')}}`);
  });
  lg.append(' ', sel);
  fs.appendChild(lg);
  const hint = document.createElement('span'); hint.className = 'hint'; hint.textContent = s.description || '';
  fs.appendChild(hint);
  for (const [k, ps] of Object.entries(obj.properties)) {
    const row = fieldRow(`${path}.${k}`, ps, k);
    if ((obj.required || []).includes(k)) row.querySelector('.hint').textContent = 'required; ' + row.querySelector('.hint').textContent;
    fs.appendChild(row);
  }
  return fs;
}

function buildForm(schema) {
  const form = $('form');
  form.innerHTML = '';
  const walk = (props, prefix, parent) => {
    for (const [key, s] of Object.entries(props)) {
      const path = prefix ? `${prefix}.${key}` : key;
      if (!prefix && SKIP.has(key)) continue;
      if (s.oneOf && s.oneOf.some((o) => o.type === 'object' && o.properties)) {
        parent.appendChild(choiceFieldset(path, s, key));
      } else if (s.type === 'object' && s.properties) {
        const fs = document.createElement('fieldset');
        fs.className = 'field'; fs.dataset.path = path;
        const lg = document.createElement('legend'); lg.textContent = key; lg.title = s.description || '';
        fs.appendChild(lg);
        walk(s.properties, path, fs);
        parent.appendChild(fs);
      } else {
        parent.appendChild(fieldRow(path, s, key));
      }
    }
  };
  walk(schema.properties, '', form);
}

function yamlText(v) {
  if (v === null || v === undefined) return '';
  if (typeof v === 'object') return JSON.stringify(v);
  return String(v);
}

function fillForm(spec) {
  for (const el of $('form').querySelectorAll('[name]')) {
    if (el === document.activeElement) continue;
    if (el.dataset.kind === 'choice') {
      const path = el.name.slice(0, -':choice'.length), v = get(spec, path);
      const on = v !== null && typeof v === 'object';
      if (on) S.remembered[path] = v;
      el.value = on ? 'set' : String(v);
      el.closest('fieldset').classList.toggle('off', !on);
      continue;
    }
    const v = get(spec, el.name);
    if (el.dataset.kind === 'boolean') el.checked = !!v;
    else showValue(el, v);
  }
  fillLayers(spec.layers || []);
  fillResin(spec);
  applyLock();
}

// the lock: the design's fields read-only until unlocked (picking another design stays possible)
function applyLock() {
  document.body.classList.toggle('locked', S.locked);
  document.body.dataset.locked = S.locked ? '1' : '';
  for (const el of document.querySelectorAll('#design-panel input, #design-panel select, #design-panel button, #import, #target-run')) {
    el.disabled = S.locked || el.dataset.keepDisabled === '1';
  }
  for (const el of document.querySelectorAll('fieldset.choice.off .field input')) el.disabled = true;
  $('lock').textContent = S.locked ? '🔒 Locked (unlock to edit)' : '🔓 Lock';
  $('lock').setAttribute('aria-pressed', String(S.locked));
}

// the layers table: made again only when the number of layers changes; otherwise its cells
// take the new values in place, so the field being edited keeps its focus, its text and its
// caret through a response, and the table is not laid out anew
function fillLayers(layers) {
  S.layers = layers;
  const t = document.querySelector('#layers-box table.layers');
  if (!t || t.rows.length !== layers.length + 1) { makeLayers(layers); return; }
  const last = layers[layers.length - 1];
  layers.forEach((layer, i) => {
    for (const k of ['gap_mm', 'wall_mm']) showValue(t.querySelector(`input[name="layers.${i}.${k}"]`), layer[k]);
  });
  for (const [id, v] of [['g-count', layers.length], ['g-gap0', layers[0].gap_mm], ['g-gap1', last.gap_mm],
    ['g-wall0', layers[0].wall_mm], ['g-wall1', last.wall_mm]]) showDraft($(id), v);
}

// the graded profile's inputs are a draft until "grade" is pressed: one follows the design
// only when the design's value for it changes (what the user has typed in it stays otherwise)
function showDraft(el, v) {
  const text = yamlText(v);
  if (el.dataset.shown === text || el === document.activeElement) return;
  el.value = text; el.dataset.shown = text;
}

// an input shows value v, unless it is being edited (a value set moves the caret to the end)
function showValue(el, v) {
  const text = yamlText(v);
  if (el !== document.activeElement && el.value !== text) el.value = text;
}

function makeLayers(layers) {
  const box = $('layers-box');
  box.innerHTML = '<b>layers</b> <span class="hint">innermost first; gap then lamella wall, mm</span>';
  const t = document.createElement('table'); t.className = 'layers';
  t.innerHTML = '<tr><th>#</th><th>gap_mm</th><th>wall_mm</th><th></th></tr>';
  layers.forEach((layer, i) => {
    const tr = document.createElement('tr');
    tr.innerHTML = `<td>${i + 1}</td>`;
    for (const k of ['gap_mm', 'wall_mm']) {
      const td = document.createElement('td'); td.className = 'field'; td.dataset.path = `layers.${i}.${k}`;
      const el = document.createElement('input'); el.type = 'number'; el.step = 'any'; el.name = `layers.${i}.${k}`;
      el.value = layer[k];
      el.addEventListener('change', () => setOverride(`layers.${i}.${k}`, el.value));
      td.appendChild(el); tr.appendChild(td);
    }
    const td = document.createElement('td');
    const rm = document.createElement('button'); rm.textContent = '−'; rm.title = 'remove this layer';
    rm.disabled = layers.length === 1; rm.dataset.keepDisabled = rm.disabled ? '1' : '';
    rm.onclick = () => setLayers(S.layers.filter((_, j) => j !== i));
    td.appendChild(rm); tr.appendChild(td);
    t.appendChild(tr);
  });
  box.appendChild(t);
  const notes = document.createElement('div'); notes.id = 'layer-notes'; notes.className = 'layer-notes';
  box.appendChild(notes);
  const add = document.createElement('button'); add.textContent = '+ layer';
  add.onclick = () => setLayers([...S.layers, { ...S.layers[S.layers.length - 1] }]);
  // graded profiles (the spec's {count, gap_mm: {from, to}, wall_mm: {from, to}} shorthand):
  // from layer 1 to the last, spread evenly; equal ends give one value for every layer
  const grade = document.createElement('div'); grade.className = 'graded';
  const last = layers[layers.length - 1];
  const num = (id, v, title) => `<input id="${id}" type="number" step="any" value="${v}" data-shown="${v}" title="${title}">`;
  grade.innerHTML = 'graded: ' + `<input id="g-count" type="number" min="1" step="1" value="${layers.length}" data-shown="${layers.length}" title="layers (count)"> layers, `
    + `gap ${num('g-gap0', layers[0].gap_mm, 'gap of layer 1 (innermost), mm')}→${num('g-gap1', last.gap_mm, 'gap of the last layer, mm')} mm, `
    + `wall ${num('g-wall0', layers[0].wall_mm, 'wall of layer 1 (innermost), mm')}→${num('g-wall1', last.wall_mm, 'wall of the last layer, mm')} mm `;
  const apply = document.createElement('button'); apply.textContent = 'grade'; apply.id = 'g-apply';
  const profile = (a, b) => (Number(a) === Number(b) ? `${a}` : `{from: ${a}, to: ${b}}`);
  apply.onclick = () => setOverride('layers', `{count: ${$('g-count').value}, `
    + `gap_mm: ${profile($('g-gap0').value, $('g-gap1').value)}, wall_mm: ${profile($('g-wall0').value, $('g-wall1').value)}}`);
  grade.appendChild(apply);
  box.append(add, grade);
}

function setLayers(list) {
  setOverride('layers', '[' + list.map((l) => `{gap_mm: ${l.gap_mm}, wall_mm: ${l.wall_mm}}`).join(', ') + ']');
}

// the resin control: made again only when the resin or the library's list changes
function fillResin(spec) {
  const box = $('resin-box');
  const current = spec.resin || '';
  if (box.firstChild && S.resinShown && S.resinShown[0] === current && S.resinShown[1] === S.resins) {
    box.querySelector('select[name="resin-choice"]').value = current;  // (a choice refused shows the design's again)
    return;
  }
  S.resinShown = [current, S.resins];
  box.innerHTML = '';
  const label = document.createElement('label');
  label.innerHTML = '<span title="a resin from the library: fills the lamella and fluid values the spec does not give">resin</span>';
  const sel = document.createElement('select'); sel.name = 'resin-choice';
  sel.innerHTML = '<option value="">(the spec\'s own values)</option>' +
    S.resins.map((r) => `<option value="${r.name}">${r.name} - ${r.title}</option>`).join('');
  sel.value = current;
  sel.onchange = () => setOverride('resin', sel.value || 'null');
  label.appendChild(sel);
  box.appendChild(label);
  const r = S.resins.find((x) => x.name === current);
  if (r) {
    const c = r.confidence || {};
    const d = document.createElement('div'); d.className = 'hint';
    d.textContent = `E ${r.modulus_pa.toPrecision(3)} Pa (${c.modulus_pa}), fluid ${r.viscosity_pa_s} Pa s (${c.viscosity_pa_s}), ` +
      `density ${r.lamella_density_kg_m3} kg/m3 (${c.lamella_density_kg_m3}); confidence letters as in pcprint resins`;
    box.appendChild(d);
  }
}

function setOverride(path, value) {
  if (S.locked) { fillForm(S.spec); return; }  // a locked design takes no edits
  if (path === 'layers') for (const k of [...S.overrides.keys()]) if (k.startsWith('layers.')) S.overrides.delete(k);
  S.overrides.delete(path);
  S.overrides.set(path, value);
  update();
}

function fieldFor(path) {
  if (!path) return null;
  let p = path;
  while (p) {
    const el = document.querySelector(`.field[data-path="${CSS.escape(p)}"]`);
    if (el) return el;
    p = p.includes('.') ? p.slice(0, p.lastIndexOf('.')) : '';
  }
  return null;
}

function showFindings(list) {
  document.querySelectorAll('.field-finding').forEach((e) => e.remove());
  clearLayerNotes('field-finding');
  document.querySelectorAll('.field.error, .field.warning').forEach((e) => e.classList.remove('error', 'warning'));
  const box = $('findings');
  box.innerHTML = '';
  for (const sev of ['error', 'warning', 'info']) {
    const these = list.filter((f) => f.severity === sev);
    if (!these.length) continue;
    const h = document.createElement('h3'); h.textContent = `${sev}s (${these.length})`; h.style.fontSize = '12px';
    box.appendChild(h);
    for (const f of these) {
      const d = document.createElement('div'); d.className = `finding ${sev}`;
      d.innerHTML = '<span class="msg"></span><span class="src"></span>';
      d.querySelector('.msg').textContent = f.line;
      d.querySelector('.src').textContent = f.source ? `source: ${f.source}` : '';
      box.appendChild(d);
      const el = sev !== 'info' && fieldFor(f.path);
      if (el) {
        const c = d.cloneNode(true); c.classList.add('field-finding'); c.dataset.rule = f.rule;
        attachNote(el, c, sev);
      }
    }
  }
  if (!list.length) box.textContent = 'no findings';
  offerLayerHeight(list);
}

// ---- the response ----------------------------------------------------------------------
// the x axis' tick labels: 0.1, 1, 10, 100, 1k, 10k, 100k, 1M
function hzLabel(hz) {
  if (hz >= 1e6) return `${hz / 1e6}M`;
  if (hz >= 1e3) return `${hz / 1e3}k`;
  return `${hz}`;
}

// the plot's margins grow until every label lies inside the drawing (measured, not guessed:
// the font is the page's); the viewBox scales with the panel, so what fits here fits at any
// width. The labels are measured with a canvas in the plot's font (the box SVG's getBBox
// gives: the advance width, the font's ascent and descent, the label's own rotation left
// out), so drawing the plot forces no layout of the page, and the SVG is written once
const MARGINS = { L: 40, R: 8, T: 8, B: 32 }, PAD = 3;  // PAD: the least room round a label
let fitted = null;  // the margins found last time: one pass when the labels still fit
function drawPlot() {
  const m = { ...(fitted || MARGINS) };
  let drawn = drawPlotWith(m);
  for (let pass = 0; drawn && pass < 4; pass++) {
    const over = { L: 0, R: 0, T: 0, B: 0 };
    for (const t of drawn.labels) {
      const b = labelBox(t);
      over.L = Math.max(over.L, PAD - b.x); over.R = Math.max(over.R, b.x + b.width - (640 - PAD));
      over.T = Math.max(over.T, PAD - b.y); over.B = Math.max(over.B, b.y + b.height - (300 - PAD));
    }
    if (over.L <= 0 && over.R <= 0 && over.T <= 0 && over.B <= 0) { fitted = m; break; }
    if (pass === 3) break;  // (drawn as measured)
    for (const k of Object.keys(m)) if (over[k] > 0) m[k] += Math.ceil(over[k]) + 2;
    drawn = drawPlotWith(m);
  }
  if (drawn) $('plot').innerHTML = drawn.svg;
}

// a label's box in the plot's units: its text's advance width from its anchor, from the
// font's ascent above the baseline to its descent below (the widths of texts seen before
// are kept)
const TEXT = { ctx: null, widths: new Map(), ascent: 0, descent: 0 };
function labelBox({ x, y, anchor, text }) {
  if (!TEXT.ctx) {
    const cs = getComputedStyle($('plot'));  // (once: the font of the plot's labels)
    TEXT.ctx = document.createElement('canvas').getContext('2d');
    TEXT.ctx.font = `${cs.fontStyle} ${cs.fontWeight} ${cs.fontSize} ${cs.fontFamily}`;
    const probe = TEXT.ctx.measureText('0');
    const size = parseFloat(cs.fontSize);
    TEXT.ascent = probe.fontBoundingBoxAscent ?? 0.9 * size;
    TEXT.descent = probe.fontBoundingBoxDescent ?? 0.25 * size;
  }
  let w = TEXT.widths.get(text);
  if (w === undefined) { w = TEXT.ctx.measureText(text).width; TEXT.widths.set(text, w); }
  const x0 = anchor === 'middle' ? x - w / 2 : anchor === 'end' ? x - w : x;
  return { x: x0, y: y - TEXT.ascent, width: w, height: TEXT.ascent + TEXT.descent };
}
window.studioPlot = { labelBox };  // (for tests: the boxes against the browser's getBBox)

// the plot's SVG for margins M, and its labels (anchor point, text-anchor and text as shown:
// SVG's runs of white space collapsed to one)
function drawPlotWith(M) {
  const W = 640, H = 300, { L, R, T, B } = M;
  const cur = S.curve; if (!cur) return null;
  const labels = [];
  const label = (x, y, anchor, text) => { labels.push({ x, y, anchor, text: text.replace(/\s+/g, ' ') }); };
  const f = cur.freq_hz;
  const lx0 = Math.log10(f[0]), lx1 = Math.log10(f[f.length - 1]);
  const all = [cur, S.previous, S.overlay].filter(Boolean).flatMap((c) => c.db);
  if (S.measured) all.push(...S.measured.measured.db);
  const ymax = Math.ceil((Math.max(...all) + 3) / 10) * 10;
  const ymin = Math.max(Math.floor(Math.min(...all) / 10) * 10, ymax - 100);
  const X = (hz) => L + (Math.log10(hz) - lx0) / (lx1 - lx0) * (W - L - R);
  const Y = (db) => T + (ymax - Math.max(db, ymin)) / (ymax - ymin) * (H - T - B);
  const path = (c) => c.freq_hz.map((hz, i) => `${i ? 'L' : 'M'}${X(hz).toFixed(1)},${Y(c.db[i]).toFixed(1)}`).join('');
  let s = '';
  const [b0, b1] = S.band || [5, 1000];
  s += `<rect class="band" x="${X(b0)}" y="${T}" width="${X(b1) - X(b0)}" height="${H - T - B}"><title>${b0} Hz - ${b1} Hz (the biological corpuscle's band)</title></rect>`;
  for (let d = Math.ceil(lx0); d <= lx1; d++) {
    s += `<line class="grid" x1="${X(10 ** d)}" x2="${X(10 ** d)}" y1="${T}" y2="${H - B}"/>`;
    s += `<text class="tick x" x="${X(10 ** d)}" y="${H - B + 12}" text-anchor="middle">${hzLabel(10 ** d)}</text>`;
    label(X(10 ** d), H - B + 12, 'middle', hzLabel(10 ** d));
  }
  for (let y = ymin; y <= ymax; y += 10) {
    s += `<line class="grid" x1="${L}" x2="${W - R}" y1="${Y(y)}" y2="${Y(y)}"/><text class="tick y" x="${L - 4}" y="${Y(y) + 3}" text-anchor="end">${y}</text>`;
    label(L - 4, Y(y) + 3, 'end', String(y));
  }
  s += `<line class="axis" x1="${L}" x2="${L}" y1="${T}" y2="${H - B}"/><line class="axis" x1="${L}" x2="${W - R}" y1="${H - B}" y2="${H - B}"/>`;
  s += `<text x="${(L + W - R) / 2}" y="${H - B + 25}" text-anchor="middle">frequency [Hz]</text>`;
  label((L + W - R) / 2, H - B + 25, 'middle', 'frequency [Hz]');
  s += `<text x="${L - 30}" y="${(T + H - B) / 2}" transform="rotate(-90 ${L - 30} ${(T + H - B) / 2})" text-anchor="middle">|T| [dB]</text>`;
  label(L - 30, (T + H - B) / 2, 'middle', '|T| [dB]');
  if (S.previous) s += `<path class="previous" d="${path(S.previous)}"/>`;
  if (S.overlay) s += `<path class="overlay" d="${path(S.overlay)}"><title>${S.overlay.name}</title></path>`;
  if (S.measured) {
    const m = S.measured.measured, c = S.measured.measured_corner;
    if (c && c.ci95) s += `<rect class="ci" id="measured-ci" x="${X(c.ci95[0])}" y="${T}" width="${Math.max(X(c.ci95[1]) - X(c.ci95[0]), 1)}" height="${H - T - B}"><title>measured -3 dB 95 % interval</title></rect>`;
    m.freq_hz.forEach((hz, i) => { if (hz >= f[0] && hz <= f[f.length - 1]) s += `<circle class="measured" cx="${X(hz).toFixed(1)}" cy="${Y(m.db[i]).toFixed(1)}" r="1.8"/>`; });
  }
  const ci = S.interval && S.interval.corner_hz_ci95;
  if (ci) s += `<rect class="model-ci" id="model-ci" x="${X(ci[0])}" y="${T}" width="${Math.max(X(ci[1]) - X(ci[0]), 1)}" height="${H - T - B}"><title>-3 dB point 95 % interval (resin and printer): ${ci[0].toPrecision(4)}-${ci[1].toPrecision(4)} Hz</title></rect>`;
  if (S.printed && S.printed.curve) s += `<path class="printed" id="printed-curve" d="${path(S.printed.curve)}"><title>as printed (pcprint response --as-printed)</title></path>`;
  s += `<path class="curve" id="curve" d="${path(cur)}"/>`;
  if (S.corner_hz) {
    const x = X(S.corner_hz);
    s += `<line class="corner" id="corner-mark" data-hz="${S.corner_hz}" x1="${x}" x2="${x}" y1="${T}" y2="${H - B}"/>`;
    const right = x > (L + W - R) / 2;  // the label on the side with room
    s += `<text id="corner-label" x="${right ? x - 4 : x + 4}" y="${T + 22}" text-anchor="${right ? 'end' : 'start'}" fill="#c62828">-3 dB ${$('corner').textContent}</text>`;
    label(right ? x - 4 : x + 4, T + 22, right ? 'end' : 'start', `-3 dB ${$('corner').textContent}`);
  }
  let key = S.overlay ? `  <tspan id="overlay-key" class="overlay-key">— ${S.overlay.name} (overlay)</tspan>` : '';
  if (S.printed && S.printed.curve) key += '  <tspan id="printed-key" class="printed-key">— as printed</tspan>';
  s += `<text id="legend" x="${W - R - 4}" y="${T + 10}" text-anchor="end">— now  <tspan opacity="0.4">— previous</tspan>${key}</text>`;
  label(W - R - 4, T + 10, 'end', '— now  — previous' + key.replace(/<[^>]*>/g, ''));
  return { svg: s, labels };
}

async function update() {
  S.seq += 1;
  if (S.responseCtl) S.responseCtl.abort();
  // a new state: the interval of the old one is dropped (its Monte Carlo run stops within one
  // batch of draws on the server, so it does not share the cores with this response); the new
  // state's is asked for once its part is shown, or at once when the state is refused
  const interrupted = stopInterval();
  const ctl = S.responseCtl = new AbortController();
  const body = state();
  try {
    const r = await (prefetched(body) || api('/api/response', body, ctl.signal));
    if (ctl !== S.responseCtl) return;
    performance.mark('studio:answer');  // (the page's work per answer: to studio:drawn)
    showError(null);
    S.responses += 1;
    for (const k of ['corner', 'static', 'rolloff', 'fluid']) $(k).textContent = r.summary[k];
    $('peak').textContent = `${r.summary.peak} at ${r.summary.peak_at}`;
    $('design-name').textContent = r.name;
    showLoaded(r.source);
    if (S.curve && JSON.stringify(S.curve.db) !== JSON.stringify(r.curve.db)) S.previous = S.curve;
    S.curve = r.curve; S.band = r.band_hz; S.corner_hz = r.corner_hz;
    showTrust(r.trust, r.trust_line);
    showResultsFor(r, body);
    if (S.interval && S.interval.key !== JSON.stringify(body.overrides) + JSON.stringify(body.source)) {
      S.interval = null; $('interval').textContent = '-3 dB point 95 % interval: computing…';
    }
    drawPlot();
    S.spec = r.spec;
    S.lastGood = body;
    fillForm(r.spec);
    showFindings(r.findings);
    if (S.responses === 1) {
      performance.mark('studio:first-curve');
      setTimeout(() => prepareView().catch(() => {}), 0);  // (after the curve is painted; a failure shows at the first part)
    }
    document.body.dataset.ready = '1';
    document.body.dataset.responses = String(S.responses);
    performance.mark('studio:drawn');
    scheduleBuild();
  } catch (err) {
    if (err.name === 'AbortError') return;
    if (ctl === S.responseCtl) { showError(err); if (interrupted) scheduleInterval(); }
  }
}

// the trust region's verdict (the CLI's line, the verdict set apart)
function showTrust(trust, line) {
  const box = $('trust');
  box.className = 'verdict';
  box.textContent = '';
  if (!trust) return;
  box.classList.add(trust.verdict === 'inside' ? 'inside' : 'outside');
  box.dataset.verdict = trust.verdict;
  const b = document.createElement('b');
  b.textContent = trust.verdict === 'inside' ? 'inside the model\'s trust region' : `OUTSIDE the model's trust region (${trust.failed.join(', ')})`;
  const rest = document.createElement('span'); rest.className = 'line'; rest.textContent = line;
  box.append(b, rest);
}

// the -3 dB point's interval (a Monte Carlo run of a second or more) is asked for once the part
// is shown: it does not compete with the rebuild for the server's two cores
function scheduleInterval() {
  clearTimeout(S.intervalTimer);
  S.intervalTimer = setTimeout(intervalFor, 50);
}

// drops the interval asked for or in flight; whether there was one
function stopInterval() {
  const had = Boolean(S.intervalCtl || S.intervalTimer);
  clearTimeout(S.intervalTimer); S.intervalTimer = null;
  if (S.intervalCtl) { S.intervalCtl.abort(); S.intervalCtl = null; }
  return had;
}

async function intervalFor() {
  S.intervalTimer = null;
  if (S.intervalCtl) S.intervalCtl.abort();  // the latest state wins
  const ctl = S.intervalCtl = new AbortController();
  const body = state();
  try {
    const r = await api('/api/interval', { ...body, tab: S.tab + ':interval', options: cliOptions(['samples', 'seed', 'no_model_form']) }, ctl.signal);
    if (ctl !== S.intervalCtl) return;
    S.intervalCtl = null;
    if (r.superseded) return;
    S.interval = { ...r.corner_interval, key: JSON.stringify(body.overrides) + JSON.stringify(body.source) };
    $('interval').textContent = r.line;
    $('interval').dataset.ci95 = JSON.stringify(r.corner_interval.corner_hz_ci95);
    showIntervalParts(r.corner_interval);
    drawPlot();
  } catch (err) {
    if (err.name === 'AbortError') return;
    if (ctl === S.intervalCtl) { S.intervalCtl = null; $('interval').textContent = pageTerms(err.message); showIntervalParts(null); }
  }
}

// ---- the part ----------------------------------------------------------------------------
const V = {};
function initView() {
  const el = $('view');
  V.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  V.renderer.setPixelRatio(1);
  V.renderer.setSize(el.clientWidth, el.clientHeight);
  V.renderer.localClippingEnabled = true;
  V.renderer.setClearColor(0xf0f3f7);
  el.appendChild(V.renderer.domElement);
  V.scene = new THREE.Scene();
  V.camera = new THREE.PerspectiveCamera(35, el.clientWidth / el.clientHeight, 0.1, 5000);
  V.camera.up.set(0, 0, 1);
  V.controls = new OrbitControls(V.camera, V.renderer.domElement);
  V.controls.addEventListener('change', render);
  V.controls.addEventListener('start', () => { V.moved = true; document.body.dataset.viewMoved = '1'; });
  V.scene.add(new THREE.AmbientLight(0xffffff, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0); sun.position.set(1, -2, 3); V.scene.add(sun);
  const back = new THREE.DirectionalLight(0xffffff, 0.8); back.position.set(-2, 1, -1); V.scene.add(back);
  V.plane = new THREE.Plane(new THREE.Vector3(0, 1, 0), 0);
  V.partMat = new THREE.MeshLambertMaterial({ color: 0xb9b9b9, side: THREE.DoubleSide, clippingPlanes: [V.plane] });
  V.fluidMat = new THREE.MeshLambertMaterial({ color: CAVITY_COLOUR, emissive: 0x003a66, side: THREE.DoubleSide, clippingPlanes: [V.plane] });
  // the cut face's two fills: made once and kept (a material disposed frees its shader
  // program when no other uses it, and the next one compiles it again: a stall of the page
  // at every cap drawn); unlit, the face shows the fill colour itself, as the drawing does
  V.capMats = [0, 1].map(() => new THREE.MeshBasicMaterial({ side: THREE.DoubleSide }));
  window.studioView = V;
  $('section').addEventListener('input', sectionMoved);
  $('frame').addEventListener('click', () => { V.moved = false; document.body.dataset.viewMoved = ''; frame(); render(); });
  render();
}

// the camera placed so the whole part (its bounding sphere) fills the view, facing the cut
function frame() {
  if (!V.box) return;
  const c = new THREE.Vector3(), size = new THREE.Vector3();
  V.box.getCenter(c); V.box.getSize(size);
  const r = size.length() / 2;
  const fov = THREE.MathUtils.degToRad(V.camera.fov);
  const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * V.camera.aspect));  // the narrower angle
  const d = r / Math.sin(fit / 2) * 1.05;
  const dir = new THREE.Vector3(0.45, -0.8, 0.4).normalize();
  V.camera.position.copy(c).addScaledVector(dir, d);
  V.camera.near = Math.max(d / 100, 0.01); V.camera.far = d * 10; V.camera.updateProjectionMatrix();
  V.controls.target.copy(c); V.controls.update();
  document.body.dataset.framed = String((Number(document.body.dataset.framed) || 0) + 1);
}

function sectionMoved() {
  const t = Number($('section').value);
  V.plane.constant = -t * (V.radius || 1);  // three.js keeps y + constant >= 0: the half y >= t R
  document.body.dataset.section = String(V.plane.constant);
  requestCap();
  render();
}

// the cut face on the section plane y = y0: cured resin and trapped fluid as filled regions,
// sliced from the built solid by the server (GET /api/cap/KEY?y_mm=Y0), in pcprint render's
// colours. One request in flight; the newest plane position is asked for when it answers.
function requestCap() {
  if (!V.key) return;
  V.capWant = { key: V.key, y: -V.plane.constant };
  if (V.capBusy) return;
  const want = V.capWant;
  V.capBusy = true;
  api(`/api/cap/${want.key}?y_mm=${encodeURIComponent(want.y)}`).then((r) => {
    if (V.capWant.key === want.key && V.capWant.y === want.y) drawCap(r);
  }).catch(() => {}).finally(() => {
    V.capBusy = false;
    if (V.capWant.key !== want.key || V.capWant.y !== want.y) requestCap();
  });
}

function capMesh(region, y, colour, mat) {
  const xz = region.xz, pos = new Float32Array(xz.length / 2 * 3);
  for (let i = 0, j = 0; i < xz.length; i += 2, j += 3) { pos[j] = xz[i]; pos[j + 1] = y; pos[j + 2] = xz[i + 1]; }
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geom.setIndex(region.triangles);
  mat.color.set(colour);
  return new THREE.Mesh(geom, mat);
}

function drawCap(r) {
  for (const m of V.cap || []) { V.scene.remove(m); m.geometry.dispose(); }
  V.cap = [capMesh(r.resin, r.y_mm, r.colours.resin, V.capMats[0]), capMesh(r.fluid, r.y_mm, r.colours.fluid, V.capMats[1])];
  for (const m of V.cap) V.scene.add(m);
  document.querySelector('.swatch.cut-resin').style.background = r.colours.resin;
  document.querySelector('.swatch.cut-fluid').style.background = r.colours.fluid;
  document.body.dataset.capKey = r.key;
  document.body.dataset.capY = String(r.y_mm);
  render();
}

// a point of the scene [mm] as pixels of the view's canvas (for tests and tooltips)
V.toCanvas = (x, y, z) => {
  const p = new THREE.Vector3(x, y, z).project(V.camera), el = V.renderer.domElement;
  return [(p.x + 1) / 2 * el.clientWidth, (1 - p.y) / 2 * el.clientHeight];
};

// the view drawn once per task, however many changes asked for it (a rebuild sets the
// section, frames the camera and swaps the meshes: one frame, not three; a frame drawn in
// software, SwiftShader, costs the GPU process a tenth of a second or more)
let renderAsked = false;
function render() {
  if (!V.renderer || renderAsked) return;
  renderAsked = true;
  queueMicrotask(() => { renderAsked = false; V.renderer.render(V.scene, V.camera); });
}

// the shaders of the part's, the cavities' and the cut face's materials compiled before a
// part needs them: a triangle of each material (with normals, as a part's meshes have)
// compiled in a scene with the view's lights and clipping, then dropped
function warmShaders() {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(new Float32Array([0, 0, 0, 1, 0, 0, 0, 0, 1]), 3));
  g.computeVertexNormals();
  const meshes = [V.partMat, V.fluidMat, V.capMats[0]].map((m) => new THREE.Mesh(g, m));
  for (const m of meshes) V.scene.add(m);
  const done = V.renderer.compileAsync(V.scene, V.camera);
  for (const m of meshes) V.scene.remove(m);
  return done.finally(() => g.dispose());
}

function setMesh(which, buffer, mat) {
  const geom = new STLLoader().parse(buffer);
  geom.computeVertexNormals();
  if (V[which]) { V.scene.remove(V[which]); V[which].geometry.dispose(); }
  V[which] = new THREE.Mesh(geom, mat);
  V.scene.add(V[which]);
  return geom;
}

function scheduleBuild() {
  clearTimeout(S.buildTimer);
  S.buildTimer = setTimeout(build, 250);
}

async function build() {
  if (S.buildCtl) S.buildCtl.abort();       // a build in flight for an older state is dropped
  const ctl = S.buildCtl = new AbortController();
  const body = state();
  $('build-status').textContent = 'building…';
  try {
    const r = await api('/api/build', body, ctl.signal);
    if (r.superseded || ctl !== S.buildCtl) return;
    const [part, fluid] = await Promise.all([
      api(`/api/mesh/${r.key}/part`, undefined, ctl.signal), api(`/api/mesh/${r.key}/fluid`, undefined, ctl.signal)]);
    if (ctl !== S.buildCtl) return;
    // the 3D view (a WebGL context: costly in a browser drawing in software) is made in the
    // page's idle time after the first curve (prepareView), or here if the part comes first
    if (!V.renderer) {
      await loadThree();
      if (ctl !== S.buildCtl) return;
      if (!V.renderer) initView();  // (the part came before the page was idle: made now)
    }
    const g = setMesh('part', part, V.partMat);
    setMesh('fluid', fluid, V.fluidMat);
    g.computeBoundingBox();
    V.box = g.boundingBox.clone();
    const size = new THREE.Vector3(); V.box.getSize(size);
    V.radius = Math.max(size.x, size.y) / 2;
    V.key = r.key;
    sectionMoved();
    if (!V.moved) frame();  // every rebuild is framed until the user moves the view
    render();
    S.builds += 1;
    document.body.dataset.builds = String(S.builds);
    document.body.dataset.buildKey = r.key;
    const img = $('section-img');
    img.onload = () => { document.body.dataset.sectionKey = r.key; };
    img.src = `/api/section/${r.key}`;
    $('build-status').textContent = `${r.geometry.cavities} sealed cavities, ${r.geometry.triangles.toLocaleString()} triangles` +
      (r.passed ? '' : ' - design-rule errors');
    const spec = S.lastGood && JSON.stringify(S.lastGood.overrides) === JSON.stringify(body.overrides);
    if (spec) showFindings(r.findings);
    scheduleInterval();
  } catch (err) {
    if (err.name === 'AbortError') return;
    if (ctl === S.buildCtl) {
      $('build-status').textContent = 'build failed (last good part shown)'; showError(err);
      scheduleInterval();
    }
  }
}

// ---- the results side of the command line ------------------------------------------------
// what pcprint response (--temperature, --samples, --seed, --as-printed, --model whole) and
// pcprint slice report for the current design: one control per option of the command, made
// from its own click option (GET /api/response-options: flag, help, bounds, choices,
// default); the lines are the commands' own (pcprint.io.summaries, on the server)
const R = { options: [], whole: null, printedCtl: null, printedTimer: null, printedKey: null, wholeCtl: null };
S.printed = null;  // the as-printed answer for the current design (its curve is drawn)

async function initResults(asked) {
  const r = await (asked || api('/api/response-options'));
  R.options = r.options; R.whole = r.whole;
  const box = $('cli-options');
  box.innerHTML = '';
  for (const o of r.options) {
    const label = document.createElement('label');
    label.title = `${o.flag}: ${o.help}`;
    label.dataset.flag = o.flag;
    const name = document.createElement('span'); name.textContent = o.flag.slice(2);
    let el;
    if (o.kind === 'choice') {
      el = document.createElement('select');
      for (const c of o.choices) {
        const opt = document.createElement('option'); opt.value = opt.textContent = c;
        if (o.name === 'model' && c === 'whole' && !r.whole.available) { opt.disabled = true; opt.textContent = 'whole (not in this build)'; }
        el.appendChild(opt);
      }
      el.value = o.default;
    } else if (o.kind === 'flag') {
      el = document.createElement('input'); el.type = 'checkbox'; el.checked = !!o.default;
    } else {
      el = document.createElement('input'); el.type = 'number';
      el.step = o.kind === 'int' ? '1' : 'any';
      if (o.min !== undefined) el.min = o.min;
      if (o.max !== undefined) el.max = o.max;
      el.placeholder = o.name === 'temperature_c' ? '(reference)' : o.default != null ? String(o.default) : '(default)';
    }
    el.id = `cli-${o.name}`; el.dataset.option = o.name; el.dataset.kind = o.kind;
    label.append(name, ' ', el);
    if (o.metavar === 'C') label.append(' degC');  // (--temperature C: degrees Celsius)
    box.appendChild(label);
  }
  // --temperature C is --set fluid.temperature_c=C given last: the same change as the field
  $('cli-temperature_c').addEventListener('change', () => {
    const v = $('cli-temperature_c').value.trim();
    if (v === '') { if (S.overrides.delete('fluid.temperature_c')) update(); return; }
    setOverride('fluid.temperature_c', v);
  });
  for (const n of ['samples', 'seed']) {
    $(`cli-${n}`).addEventListener('change', () => { scheduleInterval(); if ($('cli-as_printed').checked) schedulePrinted(); });
  }
  $('cli-no_model_form').addEventListener('change', scheduleInterval);
  $('cli-as_printed').addEventListener('change', () => {
    if ($('cli-as_printed').checked) schedulePrinted(); else clearPrinted('');
  });
  const wholeState = () => {
    const on = $('cli-model').value === 'whole';
    $('whole-run').disabled = !on || !r.whole.available;
    $('whole-run').dataset.keepDisabled = $('whole-run').disabled ? '1' : '';
    for (const n of ['load', 'refine']) $(`cli-${n}`).disabled = !on;
    $('whole-status').textContent = !r.whole.available ? r.whole.message.replace(/^Error: /, '')
      : on ? 'slow: seconds to a minute; one solve at a time' : 'choose model whole to solve the whole part';
  };
  $('cli-model').addEventListener('change', wholeState);
  wholeState();
  $('whole-run').onclick = runWhole;
}

// the page's values of some options ('' : the command's default, left out)
function cliOptions(names) {
  const out = {};
  for (const n of names) {
    const el = $(`cli-${n}`);
    if (!el) continue;
    if (el.dataset.kind === 'flag') { out[n] = el.checked; continue; }
    if (el.value === '') continue;
    out[n] = el.dataset.kind === 'choice' ? el.value : Number(el.value);
  }
  return out;
}

// after each response: the temperature line, and the as-printed and whole results of an
// earlier design put aside
function showResultsFor(r, body) {
  const t = r.temperature;
  const el = $('cli-temperature_c');
  if (el && el !== document.activeElement) el.value = t && t.given ? String(t.temperature_c) : '';
  $('temperature-line').textContent = r.temperature_line
    || (t ? `fluid at the reference temperature ${t.reference_temperature_c} degC: viscosity ${t.viscosity_pa_s} Pa s (no fluid.temperature_c)` : '');
  const key = JSON.stringify([body.source, body.overrides]);
  if (R.printedKey !== key) {
    // (update() draws the plot once the rest of the answer is in: not twice per change)
    if ($('cli-as_printed') && $('cli-as_printed').checked) schedulePrinted(); else clearPrinted('', false);
  }
  if (R.wholeKey && R.wholeKey !== key) {
    $('whole-line').textContent = ''; $('whole-status').textContent = 'the last solve was of an earlier design; solve again';
    R.wholeKey = null;
  }
}

// the interval with its parts, as response --json has it (response.corner_interval)
function showIntervalParts(ci, table = 'interval-parts') {
  const t = $(table);
  t.innerHTML = '';
  if (!ci) return;
  const pct = (x) => (x == null ? '-' : `${x.toFixed(1)} %`);
  const hz = (c) => (c ? `${c[0].toPrecision(4)}-${c[1].toPrecision(4)} Hz` : 'none');
  const err = ci.ends_mc_error_pct;
  t.innerHTML = '<tr><th>part</th><th>95 % interval</th><th>width</th></tr>';
  const row = (name, c, w) => {
    const tr = document.createElement('tr'); tr.dataset.part = name;
    for (const [v, cls] of [[name, ''], [hz(c), 'num'], [pct(w), 'num']]) {
      const td = document.createElement('td'); td.textContent = v; if (cls) td.className = cls; tr.appendChild(td);
    }
    t.appendChild(tr);
  };
  row('all', ci.corner_hz_ci95, ci.spread_pct);
  for (const [name, p] of Object.entries(ci.parts || {})) row(name, p.corner_hz_ci95, p.spread_pct);
  const cap = document.createElement('caption'); cap.className = 'hint'; cap.id = table === 'interval-parts' ? 'interval-draws' : `${table}-draws`;
  cap.textContent = `${ci.samples} draws, seed ${ci.seed}` + (err ? `; ends' Monte Carlo error ${err.map((e) => e.toFixed(1)).join(' / ')} %` : '')
    + (ci.reason ? ` (${ci.reason})` : '');
  t.prepend(cap);
}

function clearPrinted(status, draw = true) {
  clearTimeout(R.printedTimer);
  if (R.printedCtl) { R.printedCtl.abort(); R.printedCtl = null; }
  R.printedKey = null;
  S.printed = null;
  $('printed-lines').textContent = ''; $('slice-lines').textContent = ''; $('slice-cavities').innerHTML = '';
  showIntervalParts(null, 'printed-interval-parts');
  $('printed-status').textContent = status;
  if (draw) drawPlot();
}

function schedulePrinted() {
  clearTimeout(R.printedTimer);
  R.printedTimer = setTimeout(runPrinted, 400);
}

// --as-printed: built, sliced and exposed as pcprint slice does, then modelled as printed
async function runPrinted() {
  if (R.printedCtl) R.printedCtl.abort();  // the latest state wins
  const ctl = R.printedCtl = new AbortController();
  const body = state();
  const key = JSON.stringify([body.source, body.overrides]);
  R.printedKey = key; S.printed = null; drawPlot();
  $('printed-status').textContent = 'slicing and modelling as printed… (slow: seconds)';
  $('printed-lines').textContent = ''; $('slice-lines').textContent = ''; $('slice-cavities').innerHTML = '';
  showIntervalParts(null, 'printed-interval-parts');
  try {
    const r = await api('/api/printed', { ...body, tab: S.tab + ':printed', options: cliOptions(['samples', 'seed']) }, ctl.signal);
    if (r.superseded || ctl !== R.printedCtl) return;
    S.printed = r.as_printed;
    $('printed-status').textContent = r.slice.passed ? '' : 'the rules fail: sliced anyway, as pcprint slice --force does';
    $('printed-lines').textContent = r.lines.join('\n');
    showIntervalParts(r.as_printed.corner_interval, 'printed-interval-parts');
    $('slice-lines').textContent = r.slice.lines.join('\n');
    showCavities(r.slice.cavities);
    document.body.dataset.printedKey = key;
    drawPlot();
  } catch (err) {
    if (err.name === 'AbortError') return;
    if (ctl === R.printedCtl) { $('printed-status').textContent = ''; $('printed-lines').textContent = pageTerms(err.message); }
  }
}

// pcprint slice's verdict per cavity, and the gap the as-printed model takes
function showCavities(list) {
  const t = $('slice-cavities');
  t.innerHTML = '<tr><th>cavity</th><th>verdict</th><th>narrowest open [mm]</th><th>gap designed → printed [mm]</th><th>liquid printed/designed [mL]</th></tr>';
  const f = (x, d = 3) => (x == null ? '-' : Number(x).toPrecision(d));
  for (const c of list) {
    const tr = document.createElement('tr');
    tr.dataset.verdict = c.verdict;
    tr.className = c.verdict === 'cured shut' ? 'verdict-shut' : c.verdict === 'closes in places' ? 'verdict-partly' : '';
    const cells = [String(c.layer), c.verdict, f(c.min_open_width_mm), `${f(c.gap_mm)} → ${f(c.gap_mm_as_printed)}`,
      `${f(c.as_printed_volume_mm3 / 1000, 4)} / ${f(c.designed_volume_mm3 / 1000, 4)}`];
    cells.forEach((v, i) => { const td = document.createElement('td'); td.textContent = v; if (i > 1) td.className = 'num'; tr.appendChild(td); });
    t.appendChild(tr);
  }
}

// --model whole: an explicit action (slow), never run on a field change
async function runWhole() {
  if (R.wholeCtl) R.wholeCtl.abort();
  const ctl = R.wholeCtl = new AbortController();
  const body = state();
  $('whole-status').textContent = 'solving the whole part… (seconds to a minute)';
  $('whole-line').textContent = '';
  R.wholeKey = null;  // (no line shown now: a field change has no earlier solve to put aside)
  try {
    const r = await api('/api/whole', { ...body, tab: S.tab + ':whole', options: cliOptions(['model', 'load', 'refine']) }, ctl.signal);
    if (ctl !== R.wholeCtl) return;  // a newer solve was asked for: it says what it does
    if (r.superseded) {  // the server stopped it: the page's design changed under it
      $('whole-status').textContent = 'stopped: the design changed; solve again';
      return;
    }
    R.wholeKey = JSON.stringify([body.source, body.overrides]);
    $('whole-status').textContent = '';
    $('whole-line').textContent = r.line;
    document.body.dataset.wholeKey = R.wholeKey;
  } catch (err) {
    if (err.name === 'AbortError') return;
    if (ctl === R.wholeCtl) { $('whole-status').textContent = ''; $('whole-line').textContent = pageTerms(err.message); }
  }
}

// a resin's layer-height conflict (the print.layer_height rule) offers the allowed heights
// at the resin control, the nearest first, one click each
function offerLayerHeight(list) {
  document.querySelectorAll('#resin-box .resin-fix').forEach((e) => e.remove());
  const f = list.find((x) => x.rule === 'print.layer_height' && x.severity === 'error');
  if (!f) return;
  const d = document.createElement('div'); d.className = 'resin-fix'; d.id = 'resin-fix';
  d.append(f.message + ':');
  const allowed = [...((f.data && f.data.allowed_mm) || [f.limit])].sort((a, b) => (a === f.limit ? -1 : b === f.limit ? 1 : a - b));
  for (const h of allowed) {
    const b = document.createElement('button'); b.textContent = `use ${h} mm`; b.dataset.height = String(h);
    b.title = `set print.layer_height_mm to ${h}`;
    b.disabled = S.locked;
    b.onclick = () => setOverride('print.layer_height_mm', String(h));
    d.appendChild(b);
  }
  $('resin-box').appendChild(d);
}

// ---- outputs, designs, target ----------------------------------------------------------
// the design-for-a-target panel: one control per option of pcprint design, from the table its
// flags are made from (GET /api/design-options); an empty control leaves the CLI's default
const TARGET_START = { corner_hz: '1000' };
function buildTargetOptions(options) {
  const box = $('target-options');
  box.innerHTML = '';
  for (const o of options) {
    const label = document.createElement('label');
    label.title = `${o.flag}: ${o.help}`;
    label.dataset.flag = o.flag;
    const name = document.createElement('span'); name.textContent = o.flag.slice(2);
    let el;
    if (o.kind === 'choice') {
      el = document.createElement('select');
      el.innerHTML = `<option value="">(default${o.default != null ? ': ' + o.default : ''})</option>`
        + o.choices.map((c) => `<option>${c}</option>`).join('');
    } else if (o.kind === 'flag') {
      el = document.createElement('input'); el.type = 'checkbox';
    } else {
      el = document.createElement('input');
      el.type = o.kind === 'int' ? 'number' : 'text';
      if (o.kind === 'int') { el.min = o.min; el.max = o.max; el.step = 1; }
      const d = Array.isArray(o.default) ? o.default.join(' ') : o.default;
      el.placeholder = o.name === 'from_spec' ? '(the current design)' : d != null && d !== '' ? String(d) : (o.metavar || '');
      if (TARGET_START[o.name]) el.value = TARGET_START[o.name];
    }
    el.id = `target-${o.name}`; el.dataset.option = o.name; el.dataset.kind = o.kind;
    label.append(name, ' ', el);
    box.appendChild(label);
  }
}

function targetOptions() {
  const out = {};
  for (const el of document.querySelectorAll('#target-options [data-option]')) {
    if (el.dataset.kind === 'flag') { if (el.checked) out[el.dataset.option] = true; continue; }
    if (el.value !== '') out[el.dataset.option] = el.value;
  }
  return out;
}

async function download(kind) {
  $('download-status').textContent = `preparing ${kind}…`;
  try {
    const r = await fetch(`/api/download/${kind}`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(state()) });
    if (!r.ok) { const d = await r.json(); const e = new Error(d.error.join('\n')); e.data = d; throw e; }
    const name = /filename="([^"]+)"/.exec(r.headers.get('content-disposition'))[1];
    const url = URL.createObjectURL(await r.blob());
    const a = document.createElement('a'); a.href = url; a.download = name; document.body.appendChild(a); a.click(); a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
    $('download-status').textContent = `downloaded ${name}`;
  } catch (err) { $('download-status').textContent = ''; showError(err); }
}

async function refreshDesigns(asked) {
  const list = await (asked || api('/api/designs'));
  const sel = $('designs');
  sel.innerHTML = '<option value="">(open a saved design)</option>' + list.map((d) => `<option>${d.name}</option>`).join('');
}

// the header names what is loaded (the server says which kind of source it read), and
// whether the page has changed it since
const KIND_WORDS = { preset: 'preset', design: 'saved design', initial: 'the starting spec', text: 'imported file',
  report: 'the spec in the imported report' };
function showLoaded(src) {
  if (!src) return;
  const what = S.label || `${KIND_WORDS[src.kind] || src.kind} ${src.name}`;
  $('loaded').textContent = what + (S.overrides.size ? ' (changed)' : '');
  $('loaded').dataset.kind = S.label ? 'result' : src.kind;
  const sel = $('preset');
  if (src.kind === 'preset' && !S.label) sel.value = src.name;
  else { sel.value = ''; $('preset-summary').textContent = ''; }
}

function load(source, label) {
  S.source = source; S.label = label || null; S.overrides = new Map(); S.previous = null; S.curve = null;
  update();
}

// the first design's response is asked for as soon as the page knows which design it opens
// with, while the form's schema and the lists load (the first curve does not wait for them)
function prefetch(source, asked) {
  const body = { source, overrides: [] };
  S.prefetch = { key: JSON.stringify(body), answer: asked ? asked.then(answerOf) : api('/api/response', body) };
  S.prefetch.answer.catch(() => {});  // (a failure is shown when update() reads it)
}

function prefetched(body) {
  const p = S.prefetch;
  S.prefetch = null;
  return p && p.key === JSON.stringify({ source: body.source, overrides: body.overrides }) ? p.answer : null;
}

async function init() {
  // the page's first response was asked for by index.html as it started (window.studioFirst)
  const first = await (window.studioFirst || null);
  const configAsked = first ? Promise.resolve(first.config) : api('/api/config');
  if (first) prefetch(first.body.source, first.answer);
  else configAsked.then((c) => prefetch(c.initial || { preset: '5layer' })).catch(() => {});
  // (the preset list - each preset's response and rules - fills its choices when it comes:
  // the first curve does not wait for it)
  const presetsAsked = api('/api/presets');
  // asked for now, read in turn below: the first curve waits for no round trip after another
  const resultsAsked = api('/api/response-options'), designsAsked = api('/api/designs');
  resultsAsked.catch(() => {}); designsAsked.catch(() => {});
  const [config, schema, resins, designOptions] = await Promise.all([
    configAsked, api('/api/schema'), api('/api/resins'), api('/api/design-options')]);
  S.schema = schema; S.presets = []; S.resins = resins;
  buildForm(schema);
  const sel = $('preset'), ov = $('overlay');
  const none = document.createElement('option'); none.value = ''; none.textContent = '(not a preset)'; none.disabled = true;
  sel.appendChild(none);
  const fillPresets = (presets) => {
    S.presets = presets;
    for (const p of presets) {
      const o = document.createElement('option'); o.value = p.name;
      o.textContent = p.error ? `${p.name} (does not load)` : `${p.name} - ${p.title || ''}`;
      sel.appendChild(o); ov.appendChild(o.cloneNode(true));
    }
    if (S.source && S.source.preset && !S.label) sel.value = S.source.preset;
    showSummary();
  };
  const showSummary = () => {
    const p = S.presets.find((x) => x.name === sel.value);
    $('preset-summary').textContent = p && !p.error ? `${p.size}, ${p.layers} layers, ${p.fluid_ml?.toPrecision(3)} mL, -3 dB ${Math.round(p.corner_hz)} Hz, rules ${p.rules}` : '';
  };
  sel.onchange = () => { showSummary(); load({ preset: sel.value }); };
  ov.onchange = async () => {
    if (!ov.value) { S.overlay = null; drawPlot(); return; }
    const r = await api('/api/response', { source: { preset: ov.value }, overrides: [] });
    S.overlay = { ...r.curve, name: ov.value }; drawPlot();
  };
  $('designs').onchange = () => { const n = $('designs').value; if (n) { $('save-name').value = n; load({ design: n }); } };
  // saving over a saved design asks first; the server replaces one only when told to
  $('save').onclick = async () => {
    const name = $('save-name').value;
    const save = (overwrite) => api('/api/save', { ...state(), name, overwrite });
    $('save-status').textContent = 'saving…'; $('save-status').dataset.state = 'saving';
    try {
      let r;
      try { r = await save(false); } catch (err) {
        if (!(err.data && err.data.exists)) throw err;
        if (!window.confirm(`A saved design "${name}" exists. Replace it?`)) {
          $('save-status').textContent = `not saved (${name}.yaml kept)`; return;
        }
        r = await save(true);
      }
      $('save-status').textContent = `saved ${r.file}`; $('save-status').dataset.state = 'saved';
      showError(null);
      await refreshDesigns();
    } catch (err) {
      const lines = (err.data && err.data.error) || [err.message];
      $('save-status').textContent = `not saved: ${pageTerms(lines[0]).replace(/^Error: /, '')}`;
      $('save-status').dataset.state = 'refused';
      showError(err);
    }
  };
  $('lock').onclick = () => { S.locked = !S.locked; applyLock(); };
  // import a parameter-set file (a spec, YAML or JSON): it becomes the page's design, read
  // as the CLI reads that file (its messages name it)
  $('import').onchange = async () => {
    const file = $('import').files[0];
    if (!file) return;
    load({ text: await file.text(), filename: file.name });
    $('import').value = '';
  };
  $('batch').onclick = async () => {
    $('download-status').textContent = 'building every preset and saved design…';
    try {
      const r = await fetch('/api/batch', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: '{}' });
      if (!r.ok) { const d = await r.json(); const e = new Error(d.error.join('\n')); e.data = d; throw e; }
      const url = URL.createObjectURL(await r.blob());
      const a = document.createElement('a'); a.href = url; a.download = 'pcprint-designs.zip';
      document.body.appendChild(a); a.click(); a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
      $('download-status').textContent = 'downloaded pcprint-designs.zip';
    } catch (err) { $('download-status').textContent = ''; showError(err); }
  };
  document.querySelectorAll('[data-download]').forEach((b) => { b.onclick = () => download(b.dataset.download); });
  buildTargetOptions(designOptions);
  await initResults(resultsAsked);
  $('target-run').onclick = async () => {
    $('target-status').textContent = 'searching…';
    try {
      $('target-lines').textContent = '';
      // from the current design, whatever its source (the server writes its spec), unless
      // a preset is named in --from
      const r = await api('/api/design', { ...state(), options: targetOptions() });
      $('target-status').textContent = `found: -3 dB ${Math.round(r.result.achieved.corner_hz)} Hz, ${r.result.evaluated} designs evaluated`
        + (r.result.margin_pct ? `, every free size ${r.result.margin_pct} % clear of every rule` : '');
      $('target-lines').textContent = (r.lines || []).join('\n');
      load({ text: r.text, filename: r.filename }, `design result (${r.filename}: -3 dB ${Math.round(r.result.achieved.corner_hz)} Hz)`);
    } catch (err) { $('target-status').textContent = ''; showError(err); }
  };
  // pcprint compare's options (the same names and choices): a change compares the last file again
  const compareOptions = () => Object.fromEntries([...document.querySelectorAll('#compare-options [data-option]')]
    .map((el) => [el.dataset.option, el.value]).filter(([, v]) => v !== ''));
  let compareSeq = 0; // the last comparison asked for: an earlier one that answers later is dropped
  const compare = async (file) => {
    S.measuredFile = file;
    const seq = ++compareSeq;
    $('compare-lines').textContent = 'comparing…';
    try {
      const r = await api('/api/compare', { ...state(), csv: await file.text(), filename: file.name, amp_gain: $('amp-gain').value,
        options: compareOptions() });
      if (seq !== compareSeq) return;
      S.measured = r; drawPlot();
      $('compare-lines').textContent = r.lines.join('\n');
    } catch (err) { if (seq === compareSeq) $('compare-lines').textContent = err.message; }
  };
  $('csv').onchange = () => { if ($('csv').files[0]) compare($('csv').files[0]); };
  for (const el of document.querySelectorAll('#compare-options [data-option], #amp-gain')) {
    el.addEventListener('change', () => { if (S.measuredFile) compare(S.measuredFile); });
  }
  const drop = $('drop');
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => { e.preventDefault(); drop.classList.remove('over'); if (e.dataTransfer.files[0]) compare(e.dataTransfer.files[0]); });
  await refreshDesigns(designsAsked);
  const start = config.initial || { preset: '5layer' };
  load(start);
  fillPresets(await presetsAsked);
}

init();
