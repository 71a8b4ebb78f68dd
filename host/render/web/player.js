// The skeleton player of emovae's pages (emovae view, emovae survey): clips drawn as
// animated skeletons on canvases, from joint positions computed by emovae (forward
// kinematics) and embedded in the page. Nothing is fetched: the page works offline.
// A clip: {label, frame_time, frames, bones: [[a, b], ...], sides: [per point -1, 0, 1],
// centre: the point the camera follows, hidden: a point not drawn (-1: none), points:
// [frame][point][x, y, z] flattened, in centimetres, Y up; optionally under: another clip of
// the same skeleton drawn faint beneath it (the content clip under its generated version)}.
// The camera follows the centre (the hips) across the ground (a grid a metre apart shows the
// travel) and looks at the body orthographically, from the front-left at first; dragging on a
// canvas (or the arrow keys) turns it about the body and tilts it, for every canvas at once.
"use strict";
const Player = (() => {
  const AZIMUTH = -0.6, ELEVATION = 0.12;  // radians: about the vertical axis, above the ground
  // A number the page's address gives after #key= (or &key=), else `fallback`.
  function fromHash(hash, key, fallback) {
    const m = new RegExp("(?:^|[#&])" + key + "=(-?[0-9.]+)").exec(hash || "");
    return m ? parseFloat(m[1]) : fallback;
  }
  function point(clip, f, p) {
    const i = (f * clip.count + p) * 3;
    return [clip.points[i], clip.points[i + 1], clip.points[i + 2]];
  }
  // One scale per clip (with the clip under it): its tallest frame fits the canvas.
  function prepare(clip) {
    let low = Infinity, high = -Infinity, wide = 1;
    for (const c of clip.under ? [clip, clip.under] : [clip]) {
      c.count = c.points.length / 3 / c.frames;
      for (let f = 0; f < c.frames; ++f) {
        const root = point(clip, Math.min(f, clip.frames - 1), clip.centre);
        for (let p = 0; p < c.count; ++p) {
          if (p === c.hidden) continue;
          const q = point(c, f, p);
          low = Math.min(low, q[1]);
          high = Math.max(high, q[1]);
          wide = Math.max(wide, Math.abs(q[0] - root[0]), Math.abs(q[2] - root[2]));
        }
      }
    }
    clip.ground = Math.min(low, 0);
    clip.span = Math.max(high - clip.ground, 2 * wide) * 1.15;
    return clip;
  }
  // Bones and joints of `clip` at frame f; faint: pale and wide, beneath the other.
  function skeleton(g, clip, f, screen, h, faint) {
    g.lineCap = "round";
    g.globalAlpha = faint ? 0.3 : 1;
    g.lineWidth = Math.max(2, h / 120) * (faint ? 2.2 : 1);
    for (const [a, b] of clip.bones) {
      const p = screen(point(clip, f, a)), q = screen(point(clip, f, b));
      g.strokeStyle = clip.sides[b] < 0 ? "#1f77b4" : clip.sides[b] > 0 ? "#d62728" : "#333";
      g.beginPath();
      g.moveTo(p[0], p[1]);
      g.lineTo(q[0], q[1]);
      g.stroke();
    }
    if (!faint) {
      g.fillStyle = "#111";
      for (let p = 0; p < clip.count; ++p) {
        if (p === clip.hidden) continue;
        const q = screen(point(clip, f, p));
        g.beginPath();
        g.arc(q[0], q[1], Math.max(2, h / 160), 0, 2 * Math.PI);
        g.fill();
      }
    }
    g.globalAlpha = 1;
  }
  function draw(canvas, clip, time, camera) {
    const g = canvas.getContext("2d"), w = canvas.width, h = canvas.height;
    const f = Math.min(clip.frames - 1, Math.max(0, Math.round(time / clip.frame_time)));
    const root = point(clip, f, clip.centre), scale = h / clip.span;
    const c = Math.cos(camera.azimuth), s = Math.sin(camera.azimuth);
    const ce = Math.cos(camera.elevation), se = Math.sin(camera.elevation);
    const height = clip.span * 0.45;  // the body's middle stays in place as the camera tilts
    const screen = (q) => {
      const x = q[0] - root[0], z = q[2] - root[2], y = q[1] - clip.ground - height;
      const depth = -s * x + c * z;
      return [w / 2 + (c * x + s * z) * scale, h * 0.94 - (height + y * ce - depth * se) * scale];
    };
    g.fillStyle = "#f5f5f8";
    g.fillRect(0, 0, w, h);
    // The ground: a square grid a metre apart around the body, moving as the root travels.
    g.strokeStyle = "#c8c8d4";
    g.lineWidth = 1;
    const r0 = [Math.round(root[0] / 100) * 100, clip.ground, Math.round(root[2] / 100) * 100];
    for (let k = -3; k <= 3; ++k)
      for (const [axis, other] of [[0, 2], [2, 0]]) {
        const a = r0.slice(), b = r0.slice();
        a[axis] = b[axis] = r0[axis] + k * 100;
        a[other] -= 300;
        b[other] += 300;
        const p = screen(a), q = screen(b);
        g.beginPath();
        g.moveTo(p[0], p[1]);
        g.lineTo(q[0], q[1]);
        g.stroke();
      }
    if (clip.under) skeleton(g, clip.under, Math.min(f, clip.under.frames - 1), screen, h, true);
    skeleton(g, clip, f, screen, h, false);
    return f;
  }
  // The camera of one player, turned by dragging on any of its canvases or by the arrow keys;
  // `hash` may hold az=RADIANS and el=RADIANS.
  function camera(canvases, hash, redraw) {
    const cam = { azimuth: fromHash(hash, "az", AZIMUTH), elevation: fromHash(hash, "el", ELEVATION) };
    const turn = (da, de) => {
      cam.azimuth += da;
      cam.elevation = Math.max(-0.2, Math.min(1.5, cam.elevation + de));
      redraw();
    };
    for (const canvas of canvases) {
      let from = null;
      canvas.style.cursor = "grab";
      canvas.tabIndex = 0;
      canvas.title = "drag (or the arrow keys) to turn the camera";
      canvas.addEventListener("pointerdown", (e) => { from = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
      canvas.addEventListener("pointerup", () => { from = null; });
      canvas.addEventListener("pointermove", (e) => {
        if (!from) return;
        turn((e.clientX - from[0]) * 0.01, (e.clientY - from[1]) * 0.01);
        from = [e.clientX, e.clientY];
      });
      canvas.addEventListener("keydown", (e) => {
        const step = { ArrowLeft: [-0.1, 0], ArrowRight: [0.1, 0], ArrowUp: [0, 0.1], ArrowDown: [0, -0.1] }[e.key];
        if (step) { turn(step[0], step[1]); e.preventDefault(); }
      });
    }
    return cam;
  }
  // Playback of several clips on one clock: play/pause, a time slider, speed. `hash` may hold
  // t=SECONDS (start there, paused) and play (start playing).
  function controls(container, canvases, clips, hash) {
    const duration = Math.max(...clips.map((c) => Math.max(c.frames, c.under ? c.under.frames : 0) * c.frame_time));
    const bar = document.createElement("div");
    bar.className = "controls";
    bar.innerHTML = '<button class="play">play</button> <input class="time" type="range" min="0" step="0.001"> ' +
                    '<span class="clock"></span> speed <select class="speed"><option>0.25</option><option>0.5</option>' +
                    '<option selected>1</option><option>2</option></select>';
    container.appendChild(bar);
    const button = bar.querySelector(".play"), slider = bar.querySelector(".time"), clock = bar.querySelector(".clock");
    const speed = bar.querySelector(".speed");
    slider.max = duration;
    const start = fromHash(hash, "t", null);
    let time = start === null ? 0 : Math.min(duration, Math.max(0, start));
    let playing = start === null || /(?:^|[#&])play/.test(hash || "");
    let last = null;
    const cam = camera(canvases, hash, () => render());
    function render() {
      clips.forEach((clip, i) => draw(canvases[i], clip, time, cam));
      slider.value = time;
      clock.textContent = time.toFixed(2) + " / " + duration.toFixed(2) + " s";
      button.textContent = playing ? "pause" : "play";
    }
    function tick(now) {
      if (playing && last !== null) time = (time + ((now - last) / 1000) * parseFloat(speed.value)) % duration;
      last = now;
      render();
      requestAnimationFrame(tick);
    }
    button.onclick = () => { playing = !playing; last = null; render(); };
    slider.oninput = () => { time = parseFloat(slider.value); render(); };
    render();
    requestAnimationFrame(tick);
    return { setPlaying(on) { playing = on; render(); } };
  }
  // The clips side by side, each with its label, sharing one set of controls.
  function show(container, clips, hash, size) {
    const row = document.createElement("div");
    row.className = "clips";
    const canvases = clips.map((clip) => {
      prepare(clip);
      const cell = document.createElement("figure");
      const canvas = document.createElement("canvas");
      canvas.width = size;
      canvas.height = size;
      const caption = document.createElement("figcaption");
      caption.textContent = clip.label;
      cell.append(canvas, caption);
      row.appendChild(cell);
      return canvas;
    });
    container.appendChild(row);
    return controls(container, canvases, clips, hash);
  }
  return { show };
})();
