// The skeleton player of emovae's pages (emovae view, emovae survey): clips drawn as
// animated skeletons on canvases, from joint positions computed by emovae (forward
// kinematics) and embedded in the page. Nothing is fetched: the page works offline.
// A clip: {label, frame_time, frames, bones: [[a, b], ...], sides: [per point -1, 0, 1],
// centre: the point the camera follows, hidden: a point not drawn (-1: none), points:
// [frame][point][x, y, z] flattened, in centimetres, Y up}. The camera follows the centre (the
// hips) across the ground (marks every metre show the travel) and looks at the body from the
// front-left, orthographically.
"use strict";
const Player = (() => {
  const AZIMUTH = -0.6;  // radians about the vertical axis
  function point(clip, f, p) {
    const i = (f * clip.count + p) * 3;
    return [clip.points[i], clip.points[i + 1], clip.points[i + 2]];
  }
  // One scale per clip: its tallest frame fits the canvas.
  function prepare(clip) {
    clip.count = clip.points.length / 3 / clip.frames;
    let low = Infinity, high = -Infinity, wide = 1;
    for (let f = 0; f < clip.frames; ++f) {
      const root = point(clip, f, clip.centre);
      for (let p = 0; p < clip.count; ++p) {
        if (p === clip.hidden) continue;
        const q = point(clip, f, p);
        low = Math.min(low, q[1]);
        high = Math.max(high, q[1]);
        wide = Math.max(wide, Math.abs(q[0] - root[0]), Math.abs(q[2] - root[2]));
      }
    }
    clip.ground = Math.min(low, 0);
    clip.span = Math.max(high - clip.ground, 2 * wide) * 1.15;
    return clip;
  }
  function draw(canvas, clip, time) {
    const g = canvas.getContext("2d"), w = canvas.width, h = canvas.height;
    const f = Math.min(clip.frames - 1, Math.max(0, Math.round(time / clip.frame_time)));
    const root = point(clip, f, clip.centre), scale = h / clip.span;
    const c = Math.cos(AZIMUTH), s = Math.sin(AZIMUTH);
    const screen = (q) => {
      const x = q[0] - root[0], z = q[2] - root[2];
      return [w / 2 + (c * x + s * z) * scale, h * 0.94 - (q[1] - clip.ground) * scale];
    };
    g.fillStyle = "#f5f5f8";
    g.fillRect(0, 0, w, h);
    // The ground, with a mark every metre along both axes: they move as the root travels.
    const ground = h * 0.94;
    g.strokeStyle = "#c8c8d4";
    g.lineWidth = 1;
    g.beginPath();
    g.moveTo(0, ground);
    g.lineTo(w, ground);
    g.stroke();
    for (let k = -8; k <= 8; ++k)
      for (const axis of [0, 2]) {
        const q = [root[0], clip.ground, root[2]];
        q[axis] = Math.round(root[axis] / 100) * 100 + k * 100;
        const x = screen(q)[0];
        g.beginPath();
        g.moveTo(x, ground - 4);
        g.lineTo(x, ground + 4);
        g.stroke();
      }
    g.lineCap = "round";
    g.lineWidth = Math.max(2, h / 120);
    for (const [a, b] of clip.bones) {
      const p = screen(point(clip, f, a)), q = screen(point(clip, f, b));
      g.strokeStyle = clip.sides[b] < 0 ? "#1f77b4" : clip.sides[b] > 0 ? "#d62728" : "#333";
      g.beginPath();
      g.moveTo(p[0], p[1]);
      g.lineTo(q[0], q[1]);
      g.stroke();
    }
    g.fillStyle = "#111";
    for (let p = 0; p < clip.count; ++p) {
      if (p === clip.hidden) continue;
      const q = screen(point(clip, f, p));
      g.beginPath();
      g.arc(q[0], q[1], Math.max(2, h / 160), 0, 2 * Math.PI);
      g.fill();
    }
    return f;
  }
  // Playback of several clips on one clock: play/pause, a time slider, speed. `hash` may hold
  // t=SECONDS (start there, paused) and play (start playing).
  function controls(container, canvases, clips, hash) {
    const duration = Math.max(...clips.map((c) => c.frames * c.frame_time));
    const bar = document.createElement("div");
    bar.className = "controls";
    bar.innerHTML = '<button class="play">play</button> <input class="time" type="range" min="0" step="0.001"> ' +
                    '<span class="clock"></span> speed <select class="speed"><option>0.25</option><option>0.5</option>' +
                    '<option selected>1</option><option>2</option></select>';
    container.appendChild(bar);
    const button = bar.querySelector(".play"), slider = bar.querySelector(".time"), clock = bar.querySelector(".clock");
    const speed = bar.querySelector(".speed");
    slider.max = duration;
    const start = /(?:^|[#&])t=([0-9.]+)/.exec(hash || "");
    let time = start ? Math.min(duration, parseFloat(start[1])) : 0, playing = !start || /(?:^|[#&])play/.test(hash || "");
    let last = null;
    function render() {
      clips.forEach((clip, i) => draw(canvases[i], clip, time));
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
