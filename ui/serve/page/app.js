// The page of `felis serve`: shows the workbench's frames on a canvas and sends the person's
// input back (docs/serve.md has the messages). Plain JavaScript, no build step, no external URL.
'use strict';

(() => {
  const token = new URLSearchParams(location.search).get('token') || '';
  const canvas = document.getElementById('screen');
  const context = canvas.getContext('2d', { alpha: false });
  const view = document.getElementById('view');
  const role = document.getElementById('role');
  const take = document.getElementById('take');
  const fileLabel = document.getElementById('file');
  const statsLabel = document.getElementById('stats');
  const message = document.getElementById('message');

  // What the tests and the benchmark read.
  const stats = {
    frames: 0, bytes: 0, messages: 0, latencies: [], state: null, closed: null,
    sent: 0, acked: 0,  // the last input sent, the last a drawn frame shows
    firstFrameAt: 0, lastFrameAt: 0, frameTimes: [],
  };
  window.felisStats = stats;

  let socket = null;
  let seq = 0;
  let inControl = false;
  const sentAt = new Map();  // sequence number → performance.now() of an input that changes things
  let drawing = Promise.resolve();

  // KeyboardEvent.code → the workbench's key codes (GLFW's, felis/ui/keys.hpp).
  const keyCodes = {
    Space: 32, Quote: 39, Comma: 44, Minus: 45, Period: 46, Slash: 47, Semicolon: 59, Equal: 61,
    BracketLeft: 91, Backslash: 92, BracketRight: 93, Backquote: 96,
    Escape: 256, Enter: 257, Tab: 258, Backspace: 259, Insert: 260, Delete: 261,
    ArrowRight: 262, ArrowLeft: 263, ArrowDown: 264, ArrowUp: 265, PageUp: 266, PageDown: 267,
    Home: 268, End: 269, NumpadDecimal: 330, NumpadDivide: 331, NumpadMultiply: 332,
    NumpadSubtract: 333, NumpadAdd: 334, NumpadEnter: 335,
    ShiftLeft: 340, ControlLeft: 341, AltLeft: 342, MetaLeft: 343,
    ShiftRight: 344, ControlRight: 345, AltRight: 346, MetaRight: 347,
  };
  for (let i = 0; i < 26; ++i) keyCodes['Key' + String.fromCharCode(65 + i)] = 65 + i;
  for (let i = 0; i < 10; ++i) {
    keyCodes['Digit' + i] = 48 + i;
    keyCodes['Numpad' + i] = 320 + i;
  }
  for (let i = 1; i <= 12; ++i) keyCodes['F' + i] = 289 + i;

  function mods(e) {
    return (e.ctrlKey ? 1 : 0) | (e.shiftKey ? 2 : 0) | (e.altKey ? 4 : 0) | (e.metaKey ? 8 : 0);
  }

  function send(message, measured) {
    if (!socket || socket.readyState !== WebSocket.OPEN) return;
    message.seq = ++seq;
    stats.sent = seq;
    if (measured) sentAt.set(message.seq, performance.now());
    socket.send(JSON.stringify(message));
  }

  function viewSize() {
    return { w: Math.max(1, Math.floor(view.clientWidth)), h: Math.max(1, Math.floor(view.clientHeight)) };
  }

  // The canvas shows the frame at its size, scaled down when the page is smaller.
  function place() {
    const { w, h } = viewSize();
    const scale = Math.min(1, w / canvas.width, h / canvas.height);
    canvas.style.width = Math.floor(canvas.width * scale) + 'px';
    canvas.style.height = Math.floor(canvas.height * scale) + 'px';
  }

  function framePoint(e) {
    const r = canvas.getBoundingClientRect();
    return {
      x: (e.clientX - r.left) * canvas.width / r.width,
      y: (e.clientY - r.top) * canvas.height / r.height,
    };
  }

  function show(text) {
    message.textContent = text;
    message.hidden = !text;
  }

  function onState(state) {
    stats.state = state;
    inControl = state.control;
    role.className = 'role ' + (state.control ? 'control' : 'watch');
    const others = state.clients - 1;
    role.textContent = state.control
      ? 'You control' + (others > 0 ? ` (${others} other tab${others > 1 ? 's' : ''} watching)` : '')
      : `Watching: tab ${state.controller} controls`;
    take.hidden = state.control;
    fileLabel.textContent = (state.file || 'unsaved session') + (state.modified ? ' •' : '') +
      (state.running ? ' — optimising' : '');
  }

  function onFrame(buffer) {
    const data = new DataView(buffer);
    if (buffer.byteLength < 24 || data.getUint32(0, true) !== 0x31524646) return;
    const header = {
      frame: data.getUint32(4, true), ack: data.getUint32(8, true),
      width: data.getUint16(12, true), height: data.getUint16(14, true),
      x: data.getUint16(16, true), y: data.getUint16(18, true),
    };
    const arrived = performance.now();
    const blob = new Blob([new Uint8Array(buffer, 24)], { type: 'image/jpeg' });
    // Frames are drawn in the order they came; decoding may finish out of order.
    const decoded = createImageBitmap(blob);
    drawing = drawing.then(() => decoded).then((bitmap) => {
      if (canvas.width !== header.width || canvas.height !== header.height) {
        canvas.width = header.width;
        canvas.height = header.height;
        place();
      }
      context.drawImage(bitmap, header.x, header.y);
      bitmap.close();
      const now = performance.now();
      stats.frames += 1;
      stats.bytes += buffer.byteLength;
      stats.lastFrameAt = now;
      stats.acked = Math.max(stats.acked, header.ack);
      if (!stats.firstFrameAt) stats.firstFrameAt = now;
      stats.frameTimes.push(now);
      if (stats.frameTimes.length > 600) stats.frameTimes.shift();
      for (const [s, t] of sentAt) {
        if (s <= header.ack) {
          stats.latencies.push(now - t);
          sentAt.delete(s);
        }
      }
      if (stats.latencies.length > 1000) stats.latencies.splice(0, stats.latencies.length - 1000);
      void arrived;
    }).catch((error) => console.error('frame', error));
  }

  function connect() {
    show('');
    role.textContent = 'connecting…';
    role.className = 'role';
    seq = 0;
    stats.sent = stats.acked = 0;
    sentAt.clear();
    socket = new WebSocket(`ws://${location.host}/ws?token=${encodeURIComponent(token)}`);
    socket.binaryType = 'arraybuffer';
    socket.onopen = () => {
      const { w, h } = viewSize();
      send({ t: 'hello', w, h });
      canvas.focus();
    };
    socket.onmessage = (event) => {
      stats.messages += 1;
      if (typeof event.data === 'string') {
        const state = JSON.parse(event.data);
        if (state.t === 'state') onState(state);
        // What the workbench copied (Ctrl+C in a field, a plot's "Copy values"): to the
        // person's clipboard.
        if (state.t === 'clipboard') {
          stats.clipboard = state.text;
          if (navigator.clipboard) {
            navigator.clipboard.writeText(state.text).then(
              () => show('Copied to the clipboard'),
              () => show('Copied on the server; this browser did not allow the page to set the clipboard'));
            setTimeout(() => show(''), 3000);
          }
        }
        // Input that changed nothing on screen has been taken in all the same.
        if (state.t === 'ack') stats.acked = Math.max(stats.acked, state.seq);
      } else {
        onFrame(event.data);
      }
    };
    socket.onclose = (event) => {
      stats.closed = { code: event.code, reason: event.reason };
      role.className = 'role closed';
      if (event.code === 1008) {
        role.textContent = 'closed by the server';
        show('The server closed this page\'s connection: ' + event.reason + '. Reload to reconnect.');
        return;
      }
      role.textContent = 'disconnected, reconnecting…';
      setTimeout(connect, 2000);  // the workbench goes on; a new connection shows it as it is
    };
  }

  canvas.addEventListener('pointermove', (e) => {
    const p = framePoint(e);
    send({ t: 'move', x: p.x, y: p.y }, false);
  });
  canvas.addEventListener('pointerdown', (e) => {
    canvas.focus();
    canvas.setPointerCapture(e.pointerId);
    const p = framePoint(e);
    // The browser's buttons are 0 left, 1 middle, 2 right; ImGui's 0 left, 1 right, 2 middle.
    const b = [0, 2, 1][e.button];
    if (b === undefined) return;
    send({ t: 'button', x: p.x, y: p.y, b, d: 1, m: mods(e) }, true);
    e.preventDefault();
  });
  canvas.addEventListener('pointerup', (e) => {
    const p = framePoint(e);
    const b = [0, 2, 1][e.button];
    if (b === undefined) return;
    send({ t: 'button', x: p.x, y: p.y, b, d: 0, m: mods(e) }, true);
    e.preventDefault();
  });
  canvas.addEventListener('pointerleave', () => send({ t: 'leave' }, false));
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('wheel', (e) => {
    const unit = e.deltaMode === 0 ? 100 : e.deltaMode === 1 ? 3 : 1;
    const dx = Math.max(-100, Math.min(100, -e.deltaX / unit));
    const dy = Math.max(-100, Math.min(100, -e.deltaY / unit));
    send({ t: 'wheel', dx, dy }, true);
    e.preventDefault();
  }, { passive: false });

  // The browser keeps a few keys: reload, full screen and its developer tools.
  function browserKeeps(e) {
    return e.code === 'F5' || e.code === 'F11' || e.code === 'F12' ||
      (e.ctrlKey && e.shiftKey && e.code === 'KeyI');
  }
  // Ctrl+V (or Cmd+V) is left to the browser, whose paste event sends the text (below).
  function pastes(e) {
    return (e.ctrlKey || e.metaKey) && e.code === 'KeyV';
  }
  canvas.addEventListener('keydown', (e) => {
    if (browserKeeps(e) || pastes(e)) return;
    const k = keyCodes[e.code];
    if (k !== undefined && !e.repeat) send({ t: 'key', k, d: 1, m: mods(e) }, true);
    if ([...e.key].length === 1 && !e.ctrlKey && !e.metaKey) send({ t: 'text', s: e.key }, true);
    e.preventDefault();
  });
  canvas.addEventListener('keyup', (e) => {
    if (browserKeeps(e) || pastes(e)) return;
    const k = keyCodes[e.code];
    if (k !== undefined) send({ t: 'key', k, d: 0, m: mods(e) }, false);
    e.preventDefault();
  });
  document.addEventListener('paste', (e) => {
    const text = ((e.clipboardData && e.clipboardData.getData('text')) || '')
      .replace(/\r\n?/g, '\n').replace(/[\u0000-\u0008\u000b-\u001f]/g, ' ');
    if (text) send({ t: 'paste', s: text.slice(0, 1000) }, true);
    e.preventDefault();
  });
  canvas.addEventListener('blur', () => {
    // Keys held when the page loses focus would stay down: let them go.
    for (const k of [340, 341, 342, 343, 344, 345, 346, 347]) send({ t: 'key', k, d: 0, m: 0 }, false);
  });

  let resizeTimer = 0;
  window.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => {
      place();
      const { w, h } = viewSize();
      send({ t: 'size', w, h }, false);
    }, 100);
  });

  take.addEventListener('click', () => { send({ t: 'take' }, false); canvas.focus(); });

  document.getElementById('upload').addEventListener('change', async (e) => {
    const file = e.target.files[0];
    e.target.value = '';
    if (!file) return;
    try {
      const response = await fetch(`upload?token=${encodeURIComponent(token)}&name=${encodeURIComponent(file.name)}`,
        { method: 'POST', body: file });
      show((response.ok ? '' : 'Upload refused: ') + (await response.text()));
    } catch (error) {
      show('Upload failed: ' + error);
    }
    setTimeout(() => show(''), 6000);
  });

  setInterval(() => {
    const now = performance.now();
    const recent = stats.frameTimes.filter((t) => now - t < 1000).length;
    const sorted = stats.latencies.slice(-50).sort((a, b) => a - b);
    const median = sorted.length ? sorted[Math.floor(sorted.length / 2)].toFixed(0) + ' ms' : '–';
    statsLabel.textContent = `${recent} fps · ${(stats.bytes / 1024).toFixed(0)} kB · latency ${median}`;
  }, 1000);

  place();
  connect();
})();
