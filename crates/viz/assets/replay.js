// Animated replay of trajectory episodes (the rollout JSON Lines format), inline in the
// report: play, pause, speed, scrub, step counter, captures highlighted. A location hash
// such as #step=25 opens every replay at that step (used by the headless-browser test).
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
    var trails = {}, markers = {}, pi = 0, ei = 0;
    ids.forEach(function (id) {
      var c = id[0] === "p" ? pColors[pi++ % 4] : eColors[ei++ % 4];
      trails[id] = el("polyline", { fill: "none", stroke: c, "stroke-width": 1.5, id: "trail-" + index + "-" + id }, svg);
      markers[id] = el("circle", { r: 5, fill: c, id: "marker-" + index + "-" + id, "class": "marker" }, svg);
    });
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
        markers[id].setAttribute("cx", sx(now.x).toFixed(1));
        markers[id].setAttribute("cy", sy(now.y).toFixed(1));
        markers[id].setAttribute("class", now.active ? "marker" : "marker captured");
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
