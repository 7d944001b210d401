// Animated replay of trajectory episodes (the rollout JSON Lines format), inline in the
// report: play, pause, speed, scrub, step counter, captures highlighted, and a legend.
// Pursuers are circles with their capture radius drawn around them and a dashed line to the
// evader they are allocated to; evaders are squares; every UAV leaves a trail. A location
// hash such as #step=25 opens every replay at that step (used by the headless-browser test).
(function () {
  "use strict";
  var SVG = "http://www.w3.org/2000/svg";
  function parseEpisode(text) {
    var ep = { header: null, steps: [] };
    text.split("\n").forEach(function (line) {
      if (!line.trim()) return;
      var rec = JSON.parse(line);
      if (rec.kind === "header" && !ep.header) ep.header = rec;
      else if (rec.kind === "step" && ep.header) ep.steps.push(rec);
      else if (rec.kind === "end") ep.end = rec;
    });
    return ep;
  }
  function el(name, attrs, parent) {
    var e = document.createElementNS(SVG, name);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function hashStep() {
    var m = /step=(\d+)/.exec(window.location.hash || "");
    return m ? parseInt(m[1], 10) : 0;
  }
  function setup(box, index) {
    var ep = parseEpisode(box.querySelector("script[type='application/jsonl']").textContent);
    if (!ep.header || ep.steps.length === 0) { box.appendChild(document.createTextNode("(empty episode)")); return; }
    var W = ep.header.width, H = ep.header.height, size = 460, pad = 10;
    var sx = function (x) { return pad + (x / W) * size; };
    var sy = function (y) { return pad + size - (y / H) * size; };
    var svg = el("svg", { width: size + 2 * pad, height: size + 2 * pad, "class": "replay-field" }, box.querySelector(".replay-canvas"));
    el("rect", { x: pad, y: pad, width: size, height: size, fill: "none", stroke: "#000" }, svg);
    var ids = ep.steps[0].agents.map(function (a) { return a.id; });
    var pColors = ["#1f77b4", "#17becf", "#4144b5", "#64a0e6"], eColors = ["#d62728", "#ff7f0e", "#bc2878", "#e66e5a"];
    var trails = {}, markers = {}, rings = {}, aims = {}, colors = {}, pi = 0, ei = 0;
    var radius = (ep.header.capture_radius / W) * size;
    // A crowd (more than 12 UAVs, as the PNG renders): marks the capture radius's size in
    // pixels (between 1 and 5), thin trails, no rings or aim lines.
    var crowd = ids.length > 12;
    var mark = crowd ? Math.max(1, Math.min(5, radius)) : 5;
    // Who hunts whom: the header's allocation, replaced on the steps that re-allocate.
    var targetAt = [], target = {};
    (ep.header.pursuers || []).forEach(function (p) { target[p.id] = p.target; });
    ep.steps.forEach(function (step, k) {
      (step.allocation || []).forEach(function (a) { target[a.id] = a.target; });
      targetAt[k] = Object.assign({}, target);
    });
    ids.forEach(function (id) {
      var pursuer = id[0] === "p", c = pursuer ? pColors[pi++ % 4] : eColors[ei++ % 4];
      colors[id] = c;
      if (pursuer && !crowd) {
        aims[id] = el("line", { stroke: c, "stroke-width": 1, "stroke-dasharray": "4 3", opacity: 0.7, id: "aim-" + index + "-" + id }, svg);
        rings[id] = el("circle", { r: radius.toFixed(1), fill: "none", stroke: c, "stroke-width": 1, opacity: 0.45, id: "ring-" + index + "-" + id }, svg);
      }
      trails[id] = el("polyline", { fill: "none", stroke: c, "stroke-width": crowd ? 0.75 : 2, opacity: 0.8, id: "trail-" + index + "-" + id }, svg);
    });
    ids.forEach(function (id) {
      markers[id] = id[0] === "p"
        ? el("circle", { r: mark, fill: colors[id], id: "marker-" + index + "-" + id, "class": "marker" }, svg)
        : el("rect", { width: 2 * mark, height: 2 * mark, fill: colors[id], id: "marker-" + index + "-" + id, "class": "marker" }, svg);
    });
    // Two-sided episodes name who flew the evaders (`learned`, or a scripted evader's name).
    var kinds = (ep.header.evaders || []).map(function (e) { return e.strategy; });
    var evaderLabel = kinds.length && kinds.every(function (k) { return k === kinds[0]; }) &&
      (kinds[0] === "learned" || kinds[0] === "flee") ? "evader (" + kinds[0] + ")" : "evader";
    var legend = document.createElement("div");
    legend.className = "replay-legend";
    legend.innerHTML = '<svg width="540" height="22">' +
      '<circle cx="8" cy="11" r="5" fill="#1f77b4"/><text x="18" y="15">pursuer</text>' +
      '<circle cx="88" cy="11" r="9" fill="none" stroke="#1f77b4" opacity="0.6"/><text x="102" y="15">capture radius (' + ep.header.capture_radius + ' m)</text>' +
      '<line x1="250" y1="11" x2="272" y2="11" stroke="#1f77b4" stroke-dasharray="4 3"/><text x="277" y="15">its target</text>' +
      '<rect x="350" y="6" width="10" height="10" fill="#d62728"/><text x="365" y="15" class="evader-label">' + evaderLabel + '</text>' +
      '<line x1="472" y1="11" x2="490" y2="11" stroke="#d62728" stroke-width="2"/><text x="494" y="15">trail</text>' +
      '</svg><div>black outline: captured; solid lines: where each UAV has flown so far</div>';
    box.querySelector(".replay-canvas").appendChild(legend);
    var counter = box.querySelector(".step-counter"), scrub = box.querySelector(".scrub");
    var play = box.querySelector(".play"), speed = box.querySelector(".speed"), note = box.querySelector(".events");
    scrub.max = ep.steps.length - 1;
    var t = Math.min(hashStep(), ep.steps.length - 1), timer = null;
    function draw() {
      var step = ep.steps[t];
      ids.forEach(function (id) {
        var pts = [];
        for (var k = 0; k <= t; k++) {
          var a = ep.steps[k].agents.filter(function (x) { return x.id === id; })[0];
          pts.push(sx(a.x).toFixed(1) + "," + sy(a.y).toFixed(1));
        }
        trails[id].setAttribute("points", pts.join(" "));
        var now = step.agents.filter(function (x) { return x.id === id; })[0];
        var cx = sx(now.x).toFixed(1), cy = sy(now.y).toFixed(1);
        if (id[0] === "p") {
          markers[id].setAttribute("cx", cx);
          markers[id].setAttribute("cy", cy);
          if (crowd) { return markers[id].setAttribute("class", now.active ? "marker" : "marker captured crowd"); }
          rings[id].setAttribute("cx", cx);
          rings[id].setAttribute("cy", cy);
          var goal = step.agents.filter(function (x) { return x.id === targetAt[t][id]; })[0];
          var show = goal && goal.active;
          aims[id].setAttribute("x1", cx);
          aims[id].setAttribute("y1", cy);
          aims[id].setAttribute("x2", show ? sx(goal.x).toFixed(1) : cx);
          aims[id].setAttribute("y2", show ? sy(goal.y).toFixed(1) : cy);
        } else {
          markers[id].setAttribute("x", (sx(now.x) - mark).toFixed(1));
          markers[id].setAttribute("y", (sy(now.y) - mark).toFixed(1));
        }
        markers[id].setAttribute("class", now.active ? "marker" : crowd ? "marker captured crowd" : "marker captured");
      });
      counter.textContent = "step " + step.t + " / " + ep.steps[ep.steps.length - 1].t;
      scrub.value = t;
      var caught = (step.captured || []).join(", ");
      note.textContent = caught ? "captured: " + caught : "";
    }
    function tick() {
      if (t < ep.steps.length - 1) { t += 1; draw(); } else { stop(); }
    }
    function stop() { if (timer) clearInterval(timer); timer = null; play.textContent = "play"; }
    play.addEventListener("click", function () {
      if (timer) { stop(); return; }
      if (t >= ep.steps.length - 1) t = 0;
      timer = setInterval(tick, 100 / parseFloat(speed.value));
      play.textContent = "pause";
    });
    speed.addEventListener("change", function () { if (timer) { stop(); play.click(); } });
    scrub.addEventListener("input", function () { t = parseInt(scrub.value, 10); draw(); });
    draw();
  }
  var boxes = document.querySelectorAll(".replay");
  for (var i = 0; i < boxes.length; i++) setup(boxes[i], i);
})();
