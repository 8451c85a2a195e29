// The emtm view page: draws the frames Rust computed (every body's pose and points, the point
// masses, springs and actuators, world markers) with a small perspective projection on a 2D canvas, sorted far to near. No library:
// lines and discs are all a machine's default figure needs, and a 2D canvas draws them the
// same with or without a GPU. World z is up (the models' gravity points along -z).
(function () {
  "use strict";

  const data = JSON.parse(document.getElementById("emtm-data").textContent);

  function decode(base64) {
    const text = atob(base64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }

  const frames = decode(data.frames);
  const times = data.times;
  const count = times.length;
  const stride = data.stride;
  const palette = ["#1c7ed6", "#e8590c", "#2f9e44", "#ae3ec9", "#f08c00", "#0c8599", "#c2255c", "#5c940d"];

  // One scene object per body and per point mass, with where its numbers sit in a frame.
  const objects = [];
  let offset = 0;
  data.bodies.forEach(function (body, index) {
    objects.push({ kind: "body", name: body.name, joint: body.joint, points: body.points, offset: offset,
      color: palette[index % palette.length] });
    offset += 12 + 3 * body.points.length;
  });
  data.pointMasses.forEach(function (mass) {
    objects.push({ kind: "pointMass", name: mass.name, body: mass.body, offset: offset,
      color: palette[mass.body % palette.length] });
    offset += 4;
  });
  data.elements.forEach(function (element) {
    objects.push({ kind: "element", name: element.name, element: element.kind, offset: offset });
    offset += 6;
  });
  data.worldMarkers.forEach(function (name) {
    objects.push({ kind: "worldMarker", name: name, offset: offset });
    offset += 3;
  });
  if (offset !== stride) throw new Error("emtm view: frame layout " + offset + " != stride " + stride);

  function vec(frame, at) {
    const base = frame * stride + at;
    return [frames[base], frames[base + 1], frames[base + 2]];
  }

  // The extent of everything drawn over the whole run, and the largest mass.
  const low = [Infinity, Infinity, Infinity];
  const high = [-Infinity, -Infinity, -Infinity];
  let heaviest = 0;
  function extend(p) {
    for (let k = 0; k < 3; k++) {
      if (isFinite(p[k])) { low[k] = Math.min(low[k], p[k]); high[k] = Math.max(high[k], p[k]); }
    }
  }
  for (let f = 0; f < count; f++) {
    objects.forEach(function (o) {
      extend(vec(f, o.offset));
      if (o.kind === "body") {
        for (let p = 0; p < o.points.length; p++) extend(vec(f, o.offset + 12 + 3 * p));
      } else if (o.kind === "element") {
        extend(vec(f, o.offset + 3));
      } else if (o.kind === "pointMass") {
        const m = frames[f * stride + o.offset + 3];
        if (isFinite(m)) heaviest = Math.max(heaviest, m);
      }
    });
  }
  extend([0, 0, 0]);
  const centre = [0, 1, 2].map(function (k) { return (low[k] + high[k]) / 2; });
  const size = Math.max(0.1, high[0] - low[0], high[1] - low[1], high[2] - low[2]);

  // The camera looks at the run's centre, or at a followed body's origin in the frame shown.
  const camera = { yaw: -1.1, pitch: 0.45, distance: 2.4 * size, target: centre, follow: null };
  let frame = 0;
  let playing = false;
  let simTime = count ? times[0] : 0;

  const scene = document.getElementById("scene");
  const plot = document.getElementById("plot");
  const slider = document.getElementById("slider");
  const playButton = document.getElementById("play");
  const speed = document.getElementById("speed");
  const clock = document.getElementById("clock");
  const tip = document.getElementById("tip");
  document.getElementById("title").textContent = data.model;
  document.getElementById("files").textContent = data.modelFile + " · " + data.trajectoryFile +
    (count < data.sourceRows ? " · " + count + " of " + data.sourceRows + " rows" : "");
  slider.max = String(Math.max(0, count - 1));

  // Camera basis and projection.
  let view = null;
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function unit(a) { const n = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / n, a[1] / n, a[2] / n]; }
  function updateView(width, height) {
    const followed = camera.follow === null ? null : find(camera.follow);
    camera.target = followed && count ? vec(frame, followed.offset) : centre;
    const cp = Math.cos(camera.pitch);
    const eye = [camera.target[0] + camera.distance * cp * Math.cos(camera.yaw),
      camera.target[1] + camera.distance * cp * Math.sin(camera.yaw),
      camera.target[2] + camera.distance * Math.sin(camera.pitch)];
    const forward = unit(sub(camera.target, eye));
    const right = unit(cross(forward, [0, 0, 1]));
    const up = cross(right, forward);
    view = { eye: eye, forward: forward, right: right, up: up, cx: width / 2, cy: height / 2,
      focal: 0.5 * Math.min(width, height) / Math.tan(0.35) };
  }
  function project(p) {
    const d = sub(p, view.eye);
    const depth = dot(d, view.forward);
    if (!(depth > 1e-3 * size)) return null;
    return { x: view.cx + view.focal * dot(d, view.right) / depth,
      y: view.cy - view.focal * dot(d, view.up) / depth, depth: depth };
  }

  function fitCanvas(canvas) {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
    if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
    const context = canvas.getContext("2d");
    context.setTransform(ratio, 0, 0, ratio, 0, 0);
    return { context: context, width: canvas.clientWidth, height: canvas.clientHeight };
  }

  function niceStep(span) {
    const raw = span / 10;
    const power = Math.pow(10, Math.floor(Math.log10(raw)));
    const scaled = raw / power;
    return power * (scaled < 2 ? 1 : scaled < 5 ? 2 : 5);
  }

  // What can be hovered in the last drawing: screen position, radius, label.
  let hoverTargets = [];
  // The springs and actuators of the last drawing: world and screen end points.
  let drawnElements = [];

  function drawScene() {
    const canvas = fitCanvas(scene);
    const g = canvas.context;
    updateView(canvas.width, canvas.height);
    g.clearRect(0, 0, canvas.width, canvas.height);
    hoverTargets = [];
    drawnElements = [];
    // The ground: a grid in the plane z = 0 around the machine.
    const step = niceStep(1.5 * size);
    const reach = Math.ceil(0.9 * size / step) * step;
    const gx = Math.round(centre[0] / step) * step;
    const gy = Math.round(centre[1] / step) * step;
    g.lineWidth = 1;
    g.strokeStyle = "#dde3ea";
    for (let s = -reach; s <= reach + 1e-9; s += step) {
      line(g, [gx + s, gy - reach, 0], [gx + s, gy + reach, 0]);
      line(g, [gx - reach, gy + s, 0], [gx + reach, gy + s, 0]);
    }
    // The world frame.
    const axisLength = 0.1 * size;
    ["#e03131", "#2f9e44", "#1c7ed6"].forEach(function (colour, k) {
      const end = [0, 0, 0];
      end[k] = axisLength;
      g.strokeStyle = colour;
      line(g, [0, 0, 0], end);
    });
    if (!count) return;
    // Everything else, far to near.
    const items = [];
    objects.forEach(function (o) {
      const origin = vec(frame, o.offset);
      if (o.kind === "body") {
        o.points.forEach(function (point, p) {
          const at = vec(frame, o.offset + 12 + 3 * p);
          if (point.kind === "com") {
            items.push({ type: "disc", at: at, radius: 0.012 * size, fill: "#ffffff", stroke: o.color,
              label: o.name + ".com" });
          } else {
            items.push({ type: "segment", from: origin, to: at, width: 5, stroke: o.color });
            items.push({ type: "disc", at: at, radius: 0.008 * size, fill: o.color, stroke: o.color,
              label: point.kind === "joint" ? point.name : o.name + "." + point.name });
          }
        });
        const r = frames.subarray(frame * stride + o.offset + 3, frame * stride + o.offset + 12);
        ["#e03131", "#2f9e44", "#1c7ed6"].forEach(function (colour, k) {
          const end = [origin[0] + 0.06 * size * r[k], origin[1] + 0.06 * size * r[3 + k],
            origin[2] + 0.06 * size * r[6 + k]];
          items.push({ type: "segment", from: origin, to: end, width: 1.5, stroke: colour });
        });
        items.push({ type: "disc", at: origin, radius: 0.015 * size, fill: "#343a40", stroke: o.color,
          label: o.name + " (joint " + o.joint + ")" });
      } else if (o.kind === "pointMass") {
        const mass = frames[frame * stride + o.offset + 3];
        const relative = heaviest > 0 && mass > 0 ? Math.cbrt(mass / heaviest) : 0;
        items.push({ type: "disc", sphere: true, at: origin, radius: Math.max(0.012, 0.05 * relative) * size,
          fill: o.color, stroke: "#1d2430", label: o.name + " (" + formatNumber(mass) + " kg)" });
      } else if (o.kind === "element") {
        items.push({ type: o.element, name: o.name, from: origin, to: vec(frame, o.offset + 3) });
      } else {
        items.push({ type: "disc", marker: true, at: origin, radius: 0.01 * size, fill: "#ffffff",
          stroke: "#495057", label: "world." + o.name });
      }
    });
    items.forEach(function (item) {
      if (item.type !== "disc") {
        item.a = project(item.from);
        item.b = project(item.to);
        item.depth = item.a && item.b ? (item.a.depth + item.b.depth) / 2 : null;
      } else {
        item.a = project(item.at);
        item.depth = item.a ? item.a.depth : null;
      }
    });
    items.filter(function (item) { return item.depth !== null; })
      .sort(function (x, y) { return y.depth - x.depth; })
      .forEach(function (item) {
        if (item.type === "segment") {
          g.strokeStyle = item.stroke;
          g.lineWidth = item.width;
          g.lineCap = "round";
          g.beginPath();
          g.moveTo(item.a.x, item.a.y);
          g.lineTo(item.b.x, item.b.y);
          g.stroke();
        } else if (item.type === "spring" || item.type === "actuator") {
          drawElement(g, item);
          drawnElements.push({ name: item.name, kind: item.type, from: item.from, to: item.to,
            screenFrom: [item.a.x, item.a.y], screenTo: [item.b.x, item.b.y] });
          hoverTargets.push({ x: (item.a.x + item.b.x) / 2, y: (item.a.y + item.b.y) / 2, radius: 6,
            label: item.name + " (" + item.type + ", " + formatNumber(Math.hypot.apply(null, sub(item.to, item.from))) + " m)" });
        } else {
          const radius = Math.max(2, view.focal * item.radius / item.a.depth);
          if (item.marker) {
            // A world marker: a fixed cross in a ring.
            g.strokeStyle = item.stroke;
            g.lineWidth = 1.5;
            g.beginPath();
            g.arc(item.a.x, item.a.y, radius, 0, 2 * Math.PI);
            g.moveTo(item.a.x - 1.6 * radius, item.a.y);
            g.lineTo(item.a.x + 1.6 * radius, item.a.y);
            g.moveTo(item.a.x, item.a.y - 1.6 * radius);
            g.lineTo(item.a.x, item.a.y + 1.6 * radius);
            g.stroke();
            hoverTargets.push({ x: item.a.x, y: item.a.y, radius: radius, label: item.label });
            return;
          }
          if (item.sphere) {
            // Shaded as a sphere lit from the upper left.
            const light = g.createRadialGradient(item.a.x - 0.35 * radius, item.a.y - 0.35 * radius,
              0.1 * radius, item.a.x, item.a.y, radius);
            light.addColorStop(0, "#ffffff");
            light.addColorStop(1, item.fill);
            g.fillStyle = light;
          } else {
            g.fillStyle = item.fill;
          }
          g.strokeStyle = item.stroke;
          g.lineWidth = 1.5;
          g.beginPath();
          g.arc(item.a.x, item.a.y, radius, 0, 2 * Math.PI);
          g.fill();
          g.stroke();
          hoverTargets.push({ x: item.a.x, y: item.a.y, radius: radius, label: item.label });
        }
      });
  }

  // A spring as a zigzag between its projected ends; an actuator as a barrel from its first
  // end with a thinner rod to its second.
  function drawElement(g, item) {
    const a = item.a, b = item.b;
    const dx = b.x - a.x, dy = b.y - a.y;
    const length = Math.hypot(dx, dy) || 1;
    const nx = -dy / length, ny = dx / length;
    g.lineCap = "round";
    g.lineJoin = "round";
    if (item.type === "spring") {
      const turns = 10, amplitude = Math.min(8, 0.12 * length);
      g.strokeStyle = "#2b8a3e";
      g.lineWidth = 1.8;
      g.beginPath();
      g.moveTo(a.x, a.y);
      for (let k = 0; k <= 2 * turns; k++) {
        const u = 0.1 + 0.8 * k / (2 * turns);
        const side = k === 0 || k === 2 * turns ? 0 : (k % 2 ? 1 : -1) * amplitude;
        g.lineTo(a.x + u * dx + side * nx, a.y + u * dy + side * ny);
      }
      g.lineTo(b.x, b.y);
      g.stroke();
    } else {
      g.strokeStyle = "#868e96";
      g.lineWidth = 2.5;
      g.beginPath();
      g.moveTo(a.x, a.y);
      g.lineTo(b.x, b.y);
      g.stroke();
      g.strokeStyle = "#495057";
      g.lineWidth = 7;
      g.beginPath();
      g.moveTo(a.x, a.y);
      g.lineTo(a.x + 0.55 * dx, a.y + 0.55 * dy);
      g.stroke();
    }
  }

  function line(g, from, to) {
    const a = project(from);
    const b = project(to);
    if (!a || !b) return;
    g.beginPath();
    g.moveTo(a.x, a.y);
    g.lineTo(b.x, b.y);
    g.stroke();
  }

  function formatNumber(value) {
    if (!isFinite(value)) return String(value);
    const magnitude = Math.abs(value);
    return magnitude !== 0 && (magnitude < 1e-3 || magnitude >= 1e5) ? value.toExponential(3)
      : String(Number(value.toPrecision(4)));
  }

  // The plotted columns, one strip each, with the cursor at the current time.
  const series = data.plots.map(function (p) {
    const values = decode(p.values);
    let min = Infinity, max = -Infinity;
    for (let i = 0; i < values.length; i++) {
      if (isFinite(values[i])) { min = Math.min(min, values[i]); max = Math.max(max, values[i]); }
    }
    return { name: p.name, values: values, min: min, max: max };
  });
  const t0 = count ? times[0] : 0;
  const t1 = count ? times[count - 1] : 1;
  const span = t1 > t0 ? t1 - t0 : 1;
  const plotMargin = { left: 8, right: 8, top: 4, bottom: 18 };

  function drawPlot() {
    const canvas = fitCanvas(plot);
    const g = canvas.context;
    g.clearRect(0, 0, canvas.width, canvas.height);
    const inner = canvas.width - plotMargin.left - plotMargin.right;
    const x = function (t) { return plotMargin.left + inner * (t - t0) / span; };
    g.font = "11px system-ui, sans-serif";
    if (!series.length) {
      g.fillStyle = "#8a93a0";
      g.fillText("emtm view --plot a,b plots columns here", plotMargin.left, 16);
    }
    const strip = (canvas.height - plotMargin.top - plotMargin.bottom) / Math.max(1, series.length);
    series.forEach(function (s, index) {
      const top = plotMargin.top + index * strip;
      const height = strip - 18;
      const low = s.min, high = s.max > s.min ? s.max : s.min + 1;
      const y = function (v) { return top + 14 + height * (1 - (v - low) / (high - low)); };
      g.strokeStyle = "#e9ecef";
      g.lineWidth = 1;
      g.strokeRect(plotMargin.left, top + 14, inner, height);
      g.strokeStyle = palette[index % palette.length];
      g.lineWidth = 1.5;
      g.beginPath();
      let pen = false;
      for (let i = 0; i < s.values.length; i++) {
        const v = s.values[i];
        if (!isFinite(v)) { pen = false; continue; }
        if (pen) g.lineTo(x(times[i]), y(v)); else g.moveTo(x(times[i]), y(v));
        pen = true;
      }
      g.stroke();
      g.fillStyle = "#1d2430";
      const now = s.values[frame];
      g.fillText(s.name + " = " + formatNumber(now) + "   [" + formatNumber(s.min) + ", " + formatNumber(s.max) + "]",
        plotMargin.left, top + 11);
    });
    if (count) {
      g.strokeStyle = "#d9480f";
      g.lineWidth = 1;
      g.beginPath();
      g.moveTo(x(times[frame]), plotMargin.top);
      g.lineTo(x(times[frame]), canvas.height - plotMargin.bottom);
      g.stroke();
      g.fillStyle = "#5a6473";
      g.fillText(formatNumber(t0) + " s", plotMargin.left, canvas.height - 4);
      const end = formatNumber(t1) + " s";
      g.fillText(end, canvas.width - plotMargin.right - g.measureText(end).width, canvas.height - 4);
    }
  }

  // The event log: marks on the timeline and a list beside the plot.
  const marks = document.getElementById("marks");
  const list = document.getElementById("event-list");
  const eventItems = data.events.map(function (e) {
    const mark = document.createElement("span");
    mark.style.left = (100 * (e.time - t0) / span) + "%";
    mark.title = e.event + " at " + formatNumber(e.time) + " s" + (e.text ? ": " + e.text : "");
    mark.addEventListener("click", function () { seekTime(e.time); });
    marks.appendChild(mark);
    const item = document.createElement("li");
    item.textContent = formatNumber(e.time) + " s  " + e.event + (e.text ? " — " + e.text : "");
    item.addEventListener("click", function () { seekTime(e.time); });
    list.appendChild(item);
    return { time: e.time, item: item };
  });

  function draw() {
    slider.value = String(frame);
    clock.textContent = count ? "t = " + times[frame].toFixed(3) + " s / " + formatNumber(t1) + " s" : "no frames";
    eventItems.forEach(function (e) { e.item.classList.toggle("past", count > 0 && e.time <= times[frame]); });
    drawScene();
    drawPlot();
  }

  // The last frame at or before `t`.
  function frameAt(t) {
    let lo = 0, hi = count - 1;
    if (count === 0 || t <= times[0]) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function seek(index) {
    frame = Math.max(0, Math.min(count - 1, Math.round(index)));
    simTime = count ? times[frame] : 0;
    draw();
  }
  function seekTime(t) {
    seek(frameAt(t));
    simTime = t;
  }

  let lastTick = null;
  function tick(now) {
    if (!playing) return;
    if (lastTick !== null) simTime += (now - lastTick) / 1000 * Number(speed.value);
    lastTick = now;
    if (simTime >= t1) { simTime = t1; playing = false; }
    frame = frameAt(simTime);
    draw();
    playButton.textContent = playing ? "Pause" : "Play";
    if (playing) requestAnimationFrame(tick);
  }
  function play() {
    if (playing || count < 2) return;
    if (frame >= count - 1) seek(0);
    playing = true;
    lastTick = null;
    playButton.textContent = "Pause";
    requestAnimationFrame(tick);
  }
  function pause() {
    playing = false;
    playButton.textContent = "Play";
  }
  playButton.addEventListener("click", function () { if (playing) pause(); else play(); });
  slider.addEventListener("input", function () { pause(); seek(Number(slider.value)); });

  // Orbit by dragging, zoom with the wheel, names on hover.
  let drag = null;
  scene.addEventListener("pointerdown", function (e) {
    drag = { x: e.clientX, y: e.clientY };
    scene.setPointerCapture(e.pointerId);
    scene.classList.add("dragging");
  });
  scene.addEventListener("pointermove", function (e) {
    if (drag) {
      camera.yaw -= (e.clientX - drag.x) * 0.01;
      camera.pitch = Math.max(-1.5, Math.min(1.5, camera.pitch + (e.clientY - drag.y) * 0.01));
      drag = { x: e.clientX, y: e.clientY };
      tip.hidden = true;
      drawScene();
      return;
    }
    const box = scene.getBoundingClientRect();
    const x = e.clientX - box.left, y = e.clientY - box.top;
    let best = null, bestDistance = Infinity;
    hoverTargets.forEach(function (t) {
      const d = Math.hypot(t.x - x, t.y - y);
      if (d <= Math.max(8, t.radius) && d < bestDistance) { best = t; bestDistance = d; }
    });
    tip.hidden = !best;
    if (best) {
      tip.textContent = best.label;
      tip.style.left = (x + 12) + "px";
      tip.style.top = (y + 12) + "px";
    }
  });
  function endDrag() { drag = null; scene.classList.remove("dragging"); }
  scene.addEventListener("pointerup", endDrag);
  scene.addEventListener("pointercancel", endDrag);
  scene.addEventListener("pointerleave", function () { tip.hidden = true; });
  scene.addEventListener("wheel", function (e) {
    e.preventDefault();
    camera.distance *= Math.pow(1.1, Math.sign(e.deltaY));
    camera.distance = Math.max(0.05 * size, Math.min(50 * size, camera.distance));
    drawScene();
  }, { passive: false });
  function seekFromPlot(e) {
    const box = plot.getBoundingClientRect();
    const inner = box.width - plotMargin.left - plotMargin.right;
    pause();
    seekTime(t0 + span * (e.clientX - box.left - plotMargin.left) / inner);
  }
  plot.addEventListener("pointerdown", function (e) {
    plot.setPointerCapture(e.pointerId);
    seekFromPlot(e);
  });
  plot.addEventListener("pointermove", function (e) { if (e.buttons) seekFromPlot(e); });
  window.addEventListener("resize", draw);

  function find(name) {
    return objects.find(function (o) { return o.name === name; });
  }

  // The camera menu: free, or following one body.
  const followMenu = document.getElementById("follow");
  data.bodies.forEach(function (body) {
    const option = document.createElement("option");
    option.value = body.name;
    option.textContent = body.name;
    followMenu.appendChild(option);
  });
  function follow(name) {
    const o = name === null || name === "" ? null : find(name);
    camera.follow = o && o.kind === "body" ? o.name : null;
    followMenu.value = camera.follow === null ? "" : camera.follow;
    drawScene();
    return camera.follow;
  }
  followMenu.addEventListener("change", function () { follow(followMenu.value); });
  // For tests and the console: what the scene holds and where things are in the frame shown.
  window.emtmView = {
    bodyCount: function () { return objects.filter(function (o) { return o.kind === "body"; }).length; },
    pointMassCount: function () { return objects.filter(function (o) { return o.kind === "pointMass"; }).length; },
    names: function () { return objects.map(function (o) { return o.name; }); },
    frameCount: function () { return count; },
    frame: function () { return frame; },
    time: function () { return count ? times[frame] : NaN; },
    // The world position of a body's frame origin or of a point mass, in metres.
    positionOf: function (name) {
      const o = find(name);
      return o ? vec(frame, o.offset) : null;
    },
    // The world position of a body's point (`tip`, `com`, `joint fold`).
    pointOf: function (body, point) {
      const o = find(body);
      if (!o || o.kind !== "body") return null;
      const p = o.points.findIndex(function (q) { return q.name === point; });
      return p < 0 ? null : vec(frame, o.offset + 12 + 3 * p);
    },
    // A spring's or actuator's end points as written `from -> to`, in metres.
    elementOf: function (name) {
      const o = find(name);
      return o && o.kind === "element" ? { kind: o.element, from: vec(frame, o.offset), to: vec(frame, o.offset + 3) } : null;
    },
    // The springs and actuators the last drawing drew: world and canvas end points.
    drawnElements: function () { return drawnElements.slice(); },
    worldMarkers: function () {
      return objects.filter(function (o) { return o.kind === "worldMarker"; })
        .map(function (o) { return { name: o.name, at: vec(frame, o.offset) }; });
    },
    // Follow a body with the camera (`null`: the free camera); returns the body followed.
    follow: follow,
    cameraTarget: function () { return camera.target.slice(); },
    sourceRows: function () { return data.sourceRows; },
    seek: seek,
    seekTime: seekTime,
    play: play,
    pause: pause,
  };
  if (data.follow) follow(data.follow);
  draw();
})();
