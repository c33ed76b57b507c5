// The xrl dashboard: a jobs table and a job page over xrld's /api/v1 (the same JSON as
// `xrlctl -o json`). Plain JavaScript, no build step. The bearer token (when xrld asks for one)
// lives in this tab's sessionStorage; "#token=..." in the address is taken once and removed.
"use strict";

const TOKEN_KEY = "xrl_token";
const $ = (id) => document.getElementById(id);

function token() { return sessionStorage.getItem(TOKEN_KEY) || ""; }

function headers() {
  const t = token();
  return t ? { Authorization: "Bearer " + t } : {};
}

// Fetches JSON from the API; a 401 shows the login prompt and rejects.
async function api(path, options = {}) {
  const res = await fetch(path, { ...options, headers: { ...headers(), ...(options.headers || {}) } });
  if (res.status === 401) { showLogin("the token was refused"); throw new Error("unauthenticated"); }
  const type = res.headers.get("Content-Type") || "";
  const body = type.startsWith("application/json") ? await res.json() : await res.text();
  if (!res.ok) throw new Error(body && body.message ? body.message : "HTTP " + res.status);
  return body;
}

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else if (k.startsWith("data-")) e.setAttribute(k, v); else e[k] = v;
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

function show(view) {
  for (const v of ["login", "jobs-view", "job-view"]) $(v).hidden = v !== view;
}

function showLogin(message) {
  show("login");
  $("login-error").textContent = message || "";
  $("logout").hidden = true;
}

// Route: "#" jobs table (with kind/state/parent filters), "#job=ID" a job page.
function route() {
  const params = new URLSearchParams(location.hash.slice(1));
  if (params.has("token")) {
    sessionStorage.setItem(TOKEN_KEY, params.get("token"));
    params.delete("token");
    history.replaceState(null, "", "#" + params.toString());
  }
  return params;
}

let stopStream = null;
let chart = null;

async function render() {
  if (stopStream) { stopStream(); stopStream = null; }
  const params = route();
  $("logout").hidden = !token();
  try {
    if (params.has("job")) await renderJob(params.get("job")); else await renderJobs(params);
  } catch (e) {
    if (e.message !== "unauthenticated") $("status").textContent = e.message;
  }
}

// ---- jobs table ----

let pageTokens = [""];

function fmtTime(ms) { return ms && ms !== "0" ? new Date(Number(ms)).toISOString().replace("T", " ").slice(0, 19) : ""; }
function fmtDuration(job) {
  const start = Number(job.start_time_ms || 0);
  if (!start) return "";
  const end = Number(job.end_time_ms || 0) || Date.now();
  return ((end - start) / 1000).toFixed(1) + " s";
}
// The API's enum values in words (the page never shows a raw enum name).
const STUDENTS = { STUDENT_TREE: "tree", STUDENT_LOGREG: "logistic regression", STUDENT_LINEAR: "linear regression" };
const METHODS = { METHOD_BC: "behaviour cloning", METHOD_DAGGER: "DAgger", METHOD_VIPER: "VIPER", METHOD_TUNE: "tuned tree" };
function studentName(v) { return STUDENTS[v] || "student"; }
function methodName(v) { return METHODS[v] || ""; }
// "a, b and c" of the parts that are set.
function joined(parts) { return parts.filter((p) => p !== undefined && p !== null && p !== "").join(", "); }
function specSummary(job) {
  const s = job.spec || {};
  if (s.train) return joined([s.train.env_id, s.train.timesteps && `${s.train.timesteps} steps`, `seed ${s.train.seed}`]);
  if (s.collect) return joined([s.collect.steps && `${s.collect.steps} steps`, `from ${s.collect.teacher}`]);
  if (s.distill) {
    const d = s.distill;
    const depth = d.student === "STUDENT_TREE" && d.tree && d.tree.max_depth ? `depth ${d.tree.max_depth}` : "";
    return joined([studentName(d.student), depth, methodName(d.method), d.dataset && `from ${d.dataset}`]);
  }
  if (s.evaluate) {
    const e = s.evaluate;
    return joined([`${e.episodes || "?"} episodes of ${e.policy}`, e.env_id]);
  }
  if (s.pipeline) return joined([(s.pipeline.env_ids || []).join(" "), s.pipeline.depths && s.pipeline.depths.length && `depths ${s.pipeline.depths.join(" ")}`]);
  if (s.upload) return joined([`CSV upload for ${s.upload.env_id}`, s.upload.bytes && `${s.upload.bytes} bytes`]);
  if (s.teacher_import) return `ONNX teacher for ${s.teacher_import.env_id}`;
  return "";
}

async function renderJobs(params, pageToken = "") {
  show("jobs-view");
  $("f-kind").value = params.get("kind") || "";
  $("f-state").value = params.get("state") || "";
  $("f-parent").value = params.get("parent") || "";
  const query = new URLSearchParams();
  for (const k of ["kind", "state", "parent"]) if (params.get(k)) query.set(k, params.get(k));
  query.set("page_size", $("f-size").value || "50");
  if (pageToken) query.set("page_token", pageToken);
  const page = await api("/api/v1/jobs?" + query.toString());
  $("status").textContent = "connected";
  const body = $("jobs-table").tBodies[0];
  body.replaceChildren();
  for (const job of page.jobs) {
    body.append(el("tr", { class: "job-row", "data-id": job.id, "data-kind": job.kind, "data-state": job.state },
      el("td", {}, el("a", { href: "#job=" + job.id }, job.id)),
      el("td", {}, job.kind),
      el("td", { class: "state-" + job.state }, job.state),
      el("td", { class: "num" }, (100 * (job.progress || 0)).toFixed(0) + "%"),
      el("td", {}, job.parent ? el("a", { href: "#parent=" + job.parent }, job.parent) : ""),
      el("td", {}, fmtTime(job.create_time_ms)),
      el("td", { class: "num" }, fmtDuration(job)),
      el("td", {}, specSummary(job))));
  }
  const index = pageTokens.indexOf(pageToken);
  $("page-info").textContent = `page ${index + 1}, ${page.jobs.length} jobs`;
  $("prev").disabled = index <= 0;
  $("next").disabled = !page.next_page_token;
  $("next").onclick = () => {
    pageTokens = pageTokens.slice(0, index + 1).concat([page.next_page_token]);
    renderJobs(params, page.next_page_token);
  };
  $("prev").onclick = () => { pageTokens = [""]; renderJobs(params, ""); };
}

// ---- job page ----

function setJob(job) {
  $("job-title").textContent = `${job.kind} job ${job.id}`;
  $("job-state").textContent = job.state;
  $("job-state").className = "state-" + job.state;
  $("job-progress").value = job.progress || 0;
  $("job-progress-text").textContent = (100 * (job.progress || 0)).toFixed(1) + "%";
  $("job-error").textContent = job.error && job.error.message ? job.error.message : "";
  $("job-json").textContent = JSON.stringify(job, null, 2);
}

function curveChart() {
  if (chart || typeof Chart === "undefined") return chart;
  chart = new Chart($("curve"), {
    type: "line",
    data: { datasets: [{ label: "mean return", data: [], borderColor: "#1a5fb4", pointRadius: 0, tension: 0.1 }] },
    options: { animation: false, maintainAspectRatio: false, parsing: false,
      scales: { x: { type: "linear", title: { display: true, text: "timesteps" } },
                y: { title: { display: true, text: "return" } } } },
  });
  return chart;
}

// The curve's points; `points` replaces them, `point` appends one.
const curve = { points: [] };
function setCurve(points) { curve.points = points.slice(); drawCurve(); }
function addPoint(p) {
  const last = curve.points[curve.points.length - 1];
  if (!last || p.x > last.x) { curve.points.push(p); drawCurve(); }
}
function drawCurve() {
  $("curve").setAttribute("data-points", String(curve.points.length));
  const c = curveChart();
  if (c) { c.data.datasets[0].data = curve.points; c.update("none"); }
}

function setTrain(job) {
  const m = job.metrics && job.metrics.train;
  if (!m && !(job.response && job.response.train)) return;
  $("train-panel").hidden = false;
  if (m) {
    // Before the first episode ends the mean return is a placeholder 0: no point, no figure.
    const ended = Number(m.episodes) > 0;
    if (ended) addPoint({ x: Number(m.timesteps), y: m.mean_return });
    const rows = [["timesteps", `${m.timesteps} / ${m.total_timesteps}`], ["episodes", m.episodes],
      ["mean return", ended ? m.mean_return.toFixed(2) : "no episode has ended yet"],
      ["steps/s", m.steps_per_second.toFixed(0)],
      ["policy loss", m.policy_loss.toFixed(4)], ["value loss", m.value_loss.toFixed(4)],
      ["entropy", m.entropy.toFixed(4)], ["approx KL", m.approx_kl.toFixed(5)]];
    $("train-metrics").replaceChildren(...rows.map(([k, v]) => el("tr", {}, el("td", {}, k), el("td", {}, v))));
  }
  if (job.response && job.response.train) {
    setCurve(job.response.train.curve.map((p) => ({ x: Number(p.timesteps), y: p.mean_return })));
  }
}

async function setTree(job) {
  const d = job.response && job.response.distill;
  if (!d || !d.tree) return;
  $("tree-panel").hidden = false;
  const svg = await (await fetch(`/api/v1/jobs/${job.id}/tree.svg`, { headers: headers() })).text();
  const holder = $("tree");
  holder.innerHTML = svg.slice(svg.indexOf("<svg"));
  const box = holder.querySelector("svg");
  if (box) {
    const r = box.getBoundingClientRect();
    holder.setAttribute("data-rendered", `${Math.round(r.width)}x${Math.round(r.height)}`);
  }
  const rules = await api(`/api/v1/jobs/${job.id}/rules?format=text`);
  $("rules").textContent = rules.content;
  await setExplainForm(job, d);
  // "#job=ID&obs=a,b,c,d": an explanation link fills the form and submits it.
  const obs = route().get("obs");
  if (obs) {
    obs.split(",").forEach((v, i) => { if ($("obs-" + i)) $("obs-" + i).value = v; });
    $("explain-form").requestSubmit();
  }
}

// The environments' specs (GET /api/v1/envs), fetched once.
let envSpecs = null;
async function envSpec(envId) {
  if (!envSpecs) envSpecs = (await api("/api/v1/envs")).environments || [];
  return envSpecs.find((e) => e.id === envId) || null;
}

// One input per observation feature, named as the environment names them; without the
// environment's names, as many as the distilled model has importances, named from the tree's
// splits where a split uses the feature.
function featureNames(result, env) {
  const count = (result.feature_importances || []).length;
  if (env && env.observation_names && env.observation_names.length >= count) return env.observation_names.slice();
  const names = (result.feature_importances || []).map((_, i) => "feature " + i);
  for (const n of (result.tree && result.tree.nodes) || []) {
    if (n.feature >= 0 && n.feature < names.length && n.feature_name) names[n.feature] = n.feature_name;
  }
  return names;
}

async function setExplainForm(job, result) {
  $("explain-panel").hidden = false;
  const env = await envSpec((job.spec && job.spec.distill && job.spec.distill.env_id) || "").catch(() => null);
  const names = featureNames(result, env);
  const inputs = $("explain-inputs");
  inputs.replaceChildren(...names.map((name, i) =>
    el("label", {}, name + " ", el("input", { id: "obs-" + i, size: 8, value: "0" }))));
  $("explain-form").onsubmit = async (ev) => {
    ev.preventDefault();
    const observation = names.map((_, i) => Number($("obs-" + i).value));
    const out = $("explain-out");
    try {
      const r = await api("/api/v1/explain", { method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ id: job.id, observation }) });
      const e = r.explanation;
      out.setAttribute("data-action", String(e.action));
      out.replaceChildren(
        el("p", {}, el("strong", {}, `action ${e.action}: ${e.action_name}`)),
        el("ol", {}, ...((e.tree && e.tree.path) || []).map((s) => el("li", {}, s.text))),
        el("p", {}, "counterfactuals (the smallest change of one feature that changes the action):"),
        el("ul", {}, ...(e.counterfactuals || []).map((c) =>
          el("li", {}, `${c.name} = ${c.value.toPrecision(6)} (change ${c.change.toPrecision(4)}) -> ${c.action_name}`))));
    } catch (err) {
      out.setAttribute("data-action", "error");
      out.replaceChildren(el("p", { class: "error" }, err.message));
    }
  };
}

// An evaluate job's summary and a histogram of its episodes' returns.
function histogram(values, bins) {
  const lo = Math.min(...values), hi = Math.max(...values);
  const width = hi > lo ? (hi - lo) / bins : 1;
  const counts = new Array(hi > lo ? bins : 1).fill(0);
  for (const v of values) counts[Math.min(counts.length - 1, Math.floor((v - lo) / width))]++;
  return counts.map((n, i) => ({ from: lo + i * width, to: hi > lo ? lo + (i + 1) * width : hi, n }));
}
let returnsChart = null;
function setEvaluate(job) {
  const r = job.response && job.response.evaluate;
  if (!r) return;
  $("evaluate-panel").hidden = false;
  const s = (job.spec && job.spec.evaluate) || {};
  const f = (x, digits = 1) => Number(x).toFixed(digits);
  const rows = [["policy", s.policy], ["environment", s.env_id], ["episodes", r.episodes],
    ["mean return", `${f(r.mean_return)} ± ${f(r.std_return)}`], ["lowest, highest", `${f(r.min_return)}, ${f(r.max_return)}`]];
  if (r.reward_threshold) rows.push(["solved", `${r.solved ? "yes" : "no"} (threshold ${f(r.reward_threshold)})`]);
  if (r.fidelity !== undefined) rows.push(["fidelity to the teacher", `${f(100 * r.fidelity)}% of actions agree`]);
  if (r.action_mae !== undefined) rows.push(["action error (MAE)", f(r.action_mae, 4)]);
  $("evaluate-summary").replaceChildren(...rows.map(([k, v]) => el("tr", {}, el("td", {}, k), el("td", {}, v))));
  const returns = (r.returns || []).map(Number);
  const bins = returns.length ? histogram(returns, Math.min(20, Math.max(1, Math.ceil(Math.sqrt(returns.length))))) : [];
  const canvas = $("returns");
  canvas.setAttribute("data-bins", String(bins.length));
  canvas.setAttribute("data-episodes", String(bins.reduce((a, b) => a + b.n, 0)));
  if (returnsChart) { returnsChart.destroy(); returnsChart = null; }
  if (typeof Chart === "undefined" || !bins.length) return;
  returnsChart = new Chart(canvas, {
    type: "bar",
    data: { labels: bins.map((b) => b.from === b.to ? f(b.from) : `${f(b.from)} to ${f(b.to)}`),
      datasets: [{ label: "episodes", data: bins.map((b) => b.n), backgroundColor: "#1a5fb4" }] },
    options: { animation: false, maintainAspectRatio: false,
      scales: { x: { title: { display: true, text: "return" } },
                y: { title: { display: true, text: "episodes" }, ticks: { precision: 0 } } } },
  });
}

function setPipeline(job) {
  if (job.kind !== "pipeline") return;
  $("pipeline-panel").hidden = false;
  $("children-link").href = "#parent=" + job.id;
  const link = $("report-link");
  link.hidden = job.state !== "SUCCEEDED";
  // The report is fetched with the token, then opened from memory.
  link.onclick = async (ev) => {
    ev.preventDefault();
    const res = await fetch(`/api/v1/jobs/${job.id}/report`, { headers: headers() });
    if (!res.ok) { $("job-error").textContent = "report: HTTP " + res.status; return; }
    window.open(URL.createObjectURL(new Blob([await res.text()], { type: "text/html" })), "_blank");
  };
  const p = (job.response && job.response.pipeline) || (job.metrics && job.metrics.pipeline);
  const envs = (p && p.envs) || [];
  const rows = [el("tr", {}, ...["env", "agent", "mean return", "fidelity", "leaves"].map((h) => el("th", {}, h)))];
  for (const e of envs) for (const a of e.agents || []) {
    rows.push(el("tr", {}, el("td", {}, e.env_id), el("td", {}, a.label || a.name),
      el("td", { class: "num" }, Number(a.mean_return).toFixed(1)),
      // Continuous-action students have a distance to the teacher (MAE, R^2), not an agreement rate.
      el("td", { class: "num" }, a.fidelity !== undefined ? Number(a.fidelity).toFixed(3)
        : a.action_mae !== undefined ? `MAE ${Number(a.action_mae).toFixed(4)}` +
          (a.action_r_squared !== undefined ? `, R² ${Number(a.action_r_squared).toFixed(3)}` : "")
        : ""),
      el("td", { class: "num" }, a.n_leaves || "")));
  }
  $("agents").replaceChildren(...rows);
}

// Follows the job's Server-Sent Events (read with fetch, so the token goes in a header).
function follow(id) {
  const controller = new AbortController();
  (async () => {
    const res = await fetch(`/api/v1/jobs/${id}/events`, { headers: headers(), signal: controller.signal });
    if (!res.ok || !res.body) return;
    const reader = res.body.pipeThrough(new TextDecoderStream()).getReader();
    let buffer = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buffer += value;
      let end;
      while ((end = buffer.indexOf("\n\n")) >= 0) {
        const block = buffer.slice(0, end);
        buffer = buffer.slice(end + 2);
        const data = block.split("\n").filter((l) => l.startsWith("data: ")).map((l) => l.slice(6)).join("\n");
        if (!data || !block.startsWith("event: job")) continue;
        const job = JSON.parse(data);
        setJob(job);
        setTrain(job);
        if (job.done) { await showResult(job); }
      }
    }
  })().catch(() => {});
  return () => controller.abort();
}

async function showResult(job) {
  setTrain(job);
  setEvaluate(job);
  setPipeline(job);
  await setTree(job);
}

async function renderJob(id) {
  show("job-view");
  for (const p of ["train-panel", "tree-panel", "explain-panel", "evaluate-panel", "pipeline-panel"]) $(p).hidden = true;
  curve.points = [];
  if (chart) { chart.destroy(); chart = null; }
  const job = await api(`/api/v1/jobs/${encodeURIComponent(id)}`);
  $("status").textContent = "connected";
  setJob(job);
  if (job.kind === "train" && !job.done) {
    $("train-panel").hidden = false;
    const recorded = await api(`/api/v1/jobs/${job.id}/curve`);
    setCurve(recorded.curve.map((p) => ({ x: p.timesteps, y: p.mean_return })));
  }
  if (job.done) await showResult(job); else { setTrain(job); setPipeline(job); stopStream = follow(job.id); }
}

// ---- start ----

window.addEventListener("hashchange", render);
window.addEventListener("DOMContentLoaded", () => {
  $("login-form").onsubmit = (ev) => {
    ev.preventDefault();
    sessionStorage.setItem(TOKEN_KEY, $("login-token").value.trim());
    render();
  };
  $("logout").onclick = () => { sessionStorage.removeItem(TOKEN_KEY); showLogin(""); };
  $("filters").onsubmit = (ev) => {
    ev.preventDefault();
    const q = new URLSearchParams();
    for (const [k, id] of [["kind", "f-kind"], ["state", "f-state"], ["parent", "f-parent"]]) {
      if ($(id).value) q.set(k, $(id).value.trim());
    }
    pageTokens = [""];
    location.hash = q.toString();
    render();
  };
  render();
});
