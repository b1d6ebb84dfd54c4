/* The deck's behaviour: one slide at a time, multi-step figures as steps of a slide.

   Screens: a 1280x720 slide scaled to the window ("fixed"), or, on a phone-sized or narrow
   portrait window, the slide reflowed to the screen ("flow": figure above text, readable
   type, swipe to move).  index.html?presenter is the presenter view (current and next slide,
   notes, timer), kept in step with every other window of the deck by a BroadcastChannel
   (and postMessage between a window and the one it opened).  index.html?handout prints
   every step of every multi-step figure, one page each.

   Keys: see HELP below.  URL: #12 is slide 12, #12.3 its third step. */
(function () {
  "use strict";
  var W = 1280, H = 720;
  var params = new URLSearchParams(location.search);
  var PRESENTER = params.has("presenter"), HANDOUT = params.has("handout");
  var stage = document.getElementById("stage");
  var slides = Array.prototype.slice.call(document.querySelectorAll("#stage > .slide"));
  var deck = window.deck = {
    index: 0, step: 0, count: slides.length, ready: false, slides: slides, mode: "fixed",
    presenter: PRESENTER, handout: HANDOUT, overview: false, zoomed: false, blackout: false
  };
  var HELP = [
    ["\u2192 \u2193 Space PgDn Enter", "next step or slide"],
    ["\u2190 \u2191 Shift+Space PgUp Backspace", "previous"],
    ["Home / End", "first / last slide"],
    ["g", "go to a slide by its number"],
    ["o", "overview of all slides (Esc or Enter to leave)"],
    ["p", "presenter view in a second window"],
    ["b or .", "black screen"],
    ["z or a click on a figure", "enlarge the figure (Esc to close)"],
    ["k", "pause / play the video"],
    ["3 or the figure\u2019s 3D button", "turn the figure in 3D (drag, wheel; 0 resets, 3 or Esc closes)"],
    ["f", "full screen"],
    ["r", "presenter view: restart the timer"],
    ["?", "this help"],
    ["swipe left / right", "next / previous (touch screens)"]
  ];

  function $(sel, root) { return (root || document).querySelector(sel); }
  function $$(sel, root) { return Array.prototype.slice.call((root || document).querySelectorAll(sel)); }
  function el(tag, cls, html) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (html != null) e.innerHTML = html;
    return e;
  }
  /* The window's size in CSS pixels.  Not innerWidth: a phone browser zooms out to show
     content wider than the screen (the 1280 px stage before it is laid out), and innerWidth
     then reports that zoomed-out width. */
  function vw() { return document.documentElement.clientWidth || window.innerWidth; }
  function vh() { return document.documentElement.clientHeight || window.innerHeight; }
  function stepsOf(i) { return +(slides[i].getAttribute("data-steps") || 1); }
  function pages() { return $$("#stage > .slide"); }

  /* ---------------------------------------------------------------- layout -- */

  function chooseMode() {
    if (PRESENTER || deck.overview || deck.printing) return "fixed";
    var w = vw(), h = vh(), k = Math.min(w / W, h / H);
    return (w < 720 || (h > w && k < 0.5)) ? "flow" : "fixed";
  }

  function fixBraces(s) {
    /* Chromium draws a stretched under/over brace (or any stretchy accent) wider than the
       box it lays out for it, and clips the ink outside that box: give the operator the
       width of its base, in em so it follows later font-size changes. */
    $$("munder > mo:nth-child(2), mover > mo:nth-child(2)", s).forEach(function (mo) {
      if (mo.getAttribute("stretchy") !== "true" || mo.hasAttribute("data-w")) return;
      var base = mo.previousElementSibling, w = base.getBoundingClientRect().width;
      var px = parseFloat(getComputedStyle(mo).fontSize) * scaleOf(mo);
      if (!(w > 0 && px > 0)) return;
      mo.style.width = (w / px).toFixed(3) + "em";
      mo.setAttribute("data-w", "1");
    });
  }

  function scaleOf(node) {  // the on-screen scale of the slide holding node (1 when reflowed)
    var s = node.closest ? node.closest(".slide") : null;
    return s ? (s.getBoundingClientRect().width / s.offsetWidth || 1) : 1;
  }

  function fitEquations(c) {
    /* Each display equation on its own: split ones wrap their pieces; one still wider than
       the column is scaled down (not the text around it), to 56% on a slide, 72% on a phone
       (smaller is unreadable there); wider still, it scrolls sideways. */
    var least = 100, floor = deck.mode === "flow" ? 72 : 56;  // percent
    $$(".eq", c).forEach(function (eq) {
      eq.style.fontSize = "";
      eq.classList.remove("scroll");
      var k = 100;
      while (eq.scrollWidth > eq.clientWidth + 1 && k > floor) { k -= 4; eq.style.fontSize = k + "%"; }
      if (eq.scrollWidth > eq.clientWidth + 1) eq.classList.add("scroll");
      least = Math.min(least, k);
    });
    return least;
  }

  function overflows(c) { return c.scrollHeight > c.clientHeight + 1 || c.scrollWidth > c.clientWidth + 1; }

  function fitContent(c, shrink) {
    /* True when the column holds its text at full size.  With shrink, a column that does
       not is scaled down as a whole (the last resort: its text really is too long). */
    c.style.fontSize = "";
    var least = fitEquations(c), ok = !overflows(c) && least >= 80;
    if (!shrink || !overflows(c)) return ok;
    var base = parseFloat(getComputedStyle(c).fontSize), scale = 1;
    while (overflows(c) && scale > 0.56) {
      scale -= 0.04;
      c.style.fontSize = (base * scale) + "px";
      fitEquations(c);
    }
    return false;
  }

  function fitFigure(fig, flow) {
    var box = $(".box", fig), frames = $(".frames", fig);
    if (!box || !frames) return;
    var ar = +(frames.getAttribute("data-aspect") || 16 / 9);
    fig.style.flex = ""; box.style.flex = "";
    frames.style.width = "0px"; frames.style.height = "0px";
    var w = box.clientWidth, h = flow ? Infinity : box.clientHeight;
    if (w <= 0 || h <= 0) return;
    var fw = Math.min(w, h * ar);
    frames.style.width = Math.floor(fw) + "px";
    frames.style.height = Math.floor(fw / ar) + "px";
    box.style.flex = "none"; fig.style.flex = "none";  // the caption sits right under the picture
  }

  var SPLITS = [0.36, 0.40, 0.44, 0.48];  // text column widths tried on a two-column slide

  function fitSlide(s) {
    var flow = deck.mode === "flow";
    s.classList.add("measure");
    fixBraces(s);
    var contents = $$(".body > .content, .divider .content", s);
    if (flow) {
      contents.forEach(function (c) { c.style.fontSize = ""; c.style.flexBasis = ""; fitEquations(c); });
    } else if (s.classList.contains("layout-columns") && contents.length === 1) {
      /* Give the figure every pixel the text does not need: the narrowest text column
         that holds the text at full size wins. */
      var c = contents[0], ok = false;
      for (var i = 0; i < SPLITS.length && !ok; i++) {
        c.style.flexBasis = (SPLITS[i] * 100) + "%";
        ok = fitContent(c, false);
      }
      if (!ok) fitContent(c, true);
    } else {
      contents.forEach(function (c) { c.style.flexBasis = ""; fitContent(c, true); });
    }
    $$(".fig", s).forEach(function (f) { fitFigure(f, flow); });
    s.classList.remove("measure");
  }

  function fitAll() { pages().forEach(fitSlide); }

  function placeStage() {
    if (deck.mode === "flow" || deck.overview) { stage.style.transform = ""; return; }
    var box = PRESENTER ? $(".p-cur").getBoundingClientRect()
      : { left: 0, top: 0, width: vw(), height: vh() };
    var k = Math.min(box.width / W, box.height / H);
    var x = box.left + (box.width - W * k) / 2, y = box.top + (box.height - H * k) / 2;
    stage.style.transform = "translate(" + x + "px," + y + "px) scale(" + k + ")";
    if (PRESENTER) placeNext();
  }

  function layout(force) {
    var mode = chooseMode(), changed = mode !== deck.mode;
    deck.mode = mode;
    document.body.classList.toggle("flow", mode === "flow");
    if (changed || force || (mode === "flow" && layout.width !== vw())) fitAll();
    layout.width = vw();
    placeStage();
    if (deck.overview) placeOverview();
  }

  /* ------------------------------------------------------------ navigation -- */

  function showSteps(root, step) {
    $$(".fig", root).forEach(function (f) {
      var n = +(f.getAttribute("data-steps") || 1), k = Math.min(step, n - 1);
      $$(".frames img.step", f).forEach(function (im, j) { im.classList.toggle("on", j === k); });
      $$(".dots i", f).forEach(function (d, j) { d.classList.toggle("on", j === k); });
    });
  }

  function show() {
    var cur = slides[deck.index];
    slides.forEach(function (s, i) { s.classList.toggle("current", i === deck.index); });
    showSteps(cur, deck.step);
    $$("#stage video").forEach(function (v) {
      if (cur.contains(v) && !deck.overview) {
        if (show.last !== deck.index) { try { v.currentTime = 0; } catch (e) { /* not loaded yet */ } }
        if (v.paused && show.last !== deck.index) v.play().catch(function () {});
      } else if (!v.paused) { v.pause(); }
    });
    show.last = deck.index;
    document.body.setAttribute("data-slide", deck.index + 1);
    document.body.setAttribute("data-step", deck.step + 1);
    var n = stepsOf(deck.index), frac = slides.length > 1
      ? (deck.index + (n > 1 ? deck.step / (n - 1) : 0)) / (slides.length - 1) : 1;
    progress.style.width = (Math.min(1, frac) * 100).toFixed(3) + "%";
    var hash = "#" + (deck.index + 1) + (deck.step ? "." + (deck.step + 1) : "");
    if (location.hash !== hash) { try { history.replaceState(null, "", location.pathname + location.search + hash); } catch (e) { /* file: quirks */ } }
    if (deck.zoomed) refreshZoom();
    if (PRESENTER) showPresenter();
    if (deck.onshow) deck.onshow();  // the 3D view (view3d.js) follows the step or closes
  }

  deck.go = function (i, step, remote) {
    i = Math.max(0, Math.min(slides.length - 1, i | 0));
    var n = stepsOf(i);
    if (deck.zoomed && i !== deck.index) closeZoom();
    deck.index = i;
    deck.step = step === "last" ? n - 1 : Math.max(0, Math.min(n - 1, step | 0));
    show();
    if (!remote) tell({ kind: "go", index: deck.index, step: deck.step });
  };
  deck.next = function () {
    if (deck.step < stepsOf(deck.index) - 1) deck.go(deck.index, deck.step + 1);
    else if (deck.index < slides.length - 1) deck.go(deck.index + 1, 0);
  };
  deck.prev = function () {
    if (deck.step > 0) deck.go(deck.index, deck.step - 1);
    else if (deck.index > 0) deck.go(deck.index - 1, "last");
  };

  /* ------------------------------------------- other windows of the deck -- */

  var me = Math.random().toString(36).slice(2);
  var chan = null;
  try { chan = new BroadcastChannel("deck:" + location.pathname); } catch (e) { chan = null; }
  var peers = [];  // the window that opened this one, the presenter windows this one opened
  if (window.opener) peers.push(window.opener);

  function tell(msg) {
    msg.from = me;
    msg.role = PRESENTER ? "presenter" : "audience";
    msg.deck = "visualizing-quaternions";
    if (chan) chan.postMessage(msg);
    peers.forEach(function (w) { try { if (!w.closed) w.postMessage(msg, "*"); } catch (e) { /* gone */ } });
  }
  function hear(msg) {
    /* The presenter window is the hub: audience windows follow it, it follows any of them
       and passes the move on.  Two audience windows (a reader's two tabs) leave each other be. */
    if (!msg || msg.deck !== "visualizing-quaternions" || msg.from === me) return;
    if (msg.role === "audience" && !PRESENTER) return;
    if (msg.kind === "go" && (msg.index !== deck.index || msg.step !== deck.step)) {
      deck.go(msg.index, msg.step, true);
      if (PRESENTER) tell({ kind: "go", index: deck.index, step: deck.step });
    } else if (msg.kind === "hello" && !PRESENTER) {
      tell({ kind: "state", index: deck.index, step: deck.step });
    } else if (msg.kind === "state" && PRESENTER && !hear.greeted) {
      hear.greeted = true;  // the first audience window to answer sets where we start
      deck.go(msg.index, msg.step, true);
      tell({ kind: "go", index: deck.index, step: deck.step });
    }
  }
  if (chan) chan.onmessage = function (e) { hear(e.data); };
  window.addEventListener("message", function (e) { hear(e.data); });

  function openPresenter() {
    var url = location.href.split(/[?#]/)[0] + "?presenter#" + (deck.index + 1) + (deck.step ? "." + (deck.step + 1) : "");
    var w = window.open(url, "deck-presenter", "width=1280,height=800");
    if (w) peers.push(w);
  }

  /* ------------------------------------------------------------- overlays -- */

  var progress = el("div", "", "");
  progress.id = "progress";
  var bar = el("div", "progress-track");
  bar.appendChild(progress);
  document.body.appendChild(bar);

  var help = el("div", "overlay", "");
  help.id = "help";
  help.innerHTML = '<div class="panel" role="dialog" aria-label="Keyboard shortcuts"><h3>Keys</h3><table>' +
    HELP.map(function (r) { return "<tr><th>" + r[0] + "</th><td>" + r[1] + "</td></tr>"; }).join("") +
    "</table><p>? or Esc closes this.</p></div>";
  document.body.appendChild(help);

  var gotoBox = el("div", "overlay", '<form class="panel" role="dialog" aria-label="Go to slide">' +
    '<label>Go to slide <input type="text" inputmode="numeric" pattern="[0-9.]*" size="5" autocomplete="off"></label>' +
    '<span class="of"> of ' + slides.length + "</span></form>");
  gotoBox.id = "goto";
  document.body.appendChild(gotoBox);
  var gotoInput = $("input", gotoBox);

  var black = el("div", "");
  black.id = "black";
  document.body.appendChild(black);

  var zoom = el("div", "overlay", '<div class="zbox"></div><p class="zhint">Esc or a click closes</p>');
  zoom.id = "zoom";
  document.body.appendChild(zoom);

  function openOverlay(o) { closeOverlays(); o.classList.add("open"); }
  function closeOverlays() {
    [help, gotoBox].forEach(function (o) { o.classList.remove("open"); });
    if (document.activeElement === gotoInput) gotoInput.blur();
  }
  function toggleHelp() { if (help.classList.contains("open")) closeOverlays(); else openOverlay(help); }
  function openGoto() {
    openOverlay(gotoBox);
    gotoInput.value = "";
    gotoInput.focus();
  }
  gotoBox.addEventListener("submit", function (e) {
    e.preventDefault();
    var m = /^\s*(\d+)(?:\.(\d+))?\s*$/.exec(gotoInput.value);
    closeOverlays();
    if (m) deck.go(+m[1] - 1, m[2] ? +m[2] - 1 : 0);
  });
  function setBlack(on) {
    deck.blackout = on;
    black.classList.toggle("open", on);
  }

  /* -- a figure, full screen -- */
  var zoomed = null;  // {fig, video, home}
  function openZoom(fig) {
    if (!fig) return;
    var boxEl = $(".zbox", zoom), v = $("video", fig);
    boxEl.innerHTML = "";
    zoomed = { fig: fig, video: v, home: v ? v.parentNode : null, next: v ? v.nextSibling : null };
    if (v) {
      boxEl.appendChild(v);
      var ctl = $(".vctl", fig);
      if (ctl) { zoomed.ctl = ctl; zoomed.ctlHome = ctl.parentNode; boxEl.appendChild(ctl); }
    } else {
      boxEl.appendChild(el("img", "zimg"));
    }
    deck.zoomed = true;
    zoom.classList.add("open");
    refreshZoom();
  }
  function refreshZoom() {
    if (!zoomed || zoomed.video) return;
    var on = $(".frames img.step.on", zoomed.fig) || $(".frames img", zoomed.fig);
    var img = $(".zimg", zoom);
    if (on && img && img.getAttribute("src") !== on.getAttribute("src")) {
      img.src = on.getAttribute("src");
      img.alt = on.alt;
    }
  }
  function closeZoom() {
    if (!zoomed) return;
    if (zoomed.video) {
      zoomed.home.insertBefore(zoomed.video, zoomed.next);
      if (zoomed.ctl) zoomed.ctlHome.appendChild(zoomed.ctl);
      if (zoomed.video.paused === false) zoomed.video.play().catch(function () {});
    }
    $(".zbox", zoom).innerHTML = "";
    zoomed = null;
    deck.zoomed = false;
    zoom.classList.remove("open");
  }
  zoom.addEventListener("click", function (e) {
    if (e.target.closest(".vctl, video")) return;
    closeZoom();
  });

  /* -- videos: pause, play, scrub -- */
  function fmt(t) { t = Math.max(0, Math.floor(t || 0)); return Math.floor(t / 60) + ":" + ("0" + t % 60).slice(-2); }
  $$(".fig").forEach(function (fig) {
    var v = $("video", fig), ctl = $(".vctl", fig);
    if (!v || !ctl) return;
    var play = $(".vplay", ctl), seek = $(".vseek", ctl), time = $(".vtime", ctl), dragging = false;
    function sync() {
      ctl.classList.toggle("paused", v.paused);
      play.setAttribute("aria-label", v.paused ? "Play" : "Pause");
      if (!dragging && v.duration > 0) seek.value = Math.round(1000 * v.currentTime / v.duration);
      time.textContent = fmt(v.currentTime) + " / " + fmt(v.duration);
    }
    ["play", "pause", "timeupdate", "loadedmetadata", "seeked"].forEach(function (ev) { v.addEventListener(ev, sync); });
    play.addEventListener("click", function () { if (v.paused) v.play().catch(function () {}); else v.pause(); });
    seek.addEventListener("input", function () {
      dragging = true;
      v.pause();
      if (v.duration > 0) v.currentTime = v.duration * seek.value / 1000;
    });
    seek.addEventListener("change", function () { dragging = false; sync(); seek.blur(); });  // keys: the deck's again
    v.addEventListener("click", function () { if (v.paused) v.play().catch(function () {}); else v.pause(); });
    $(".vzoom", ctl).addEventListener("click", function () { if (deck.zoomed) closeZoom(); else openZoom(fig); });
    sync();
  });
  function toggleVideo() {
    var v = deck.zoomed && zoomed.video ? zoomed.video : $("video", slides[deck.index]);
    if (!v) return;
    if (v.paused) v.play().catch(function () {}); else v.pause();
  }

  /* ------------------------------------------------------------- overview -- */

  var ovSel = 0;
  function placeOverview() {
    var w = stage.clientWidth || vw(), gap = 16;
    var cols = Math.max(2, Math.floor((w - gap) / (250 + gap)));
    var tw = (w - gap * (cols + 1)) / cols, k = tw / W, th = H * k;
    slides.forEach(function (s, i) {
      var x = gap + (i % cols) * (tw + gap), y = gap + Math.floor(i / cols) * (th + gap);
      s.style.transform = "translate(" + x + "px," + y + "px) scale(" + k + ")";
    });
    placeOverview.cols = cols;
  }
  function selectTile(i) {
    ovSel = Math.max(0, Math.min(slides.length - 1, i));
    slides.forEach(function (s, j) { s.classList.toggle("sel", j === ovSel); });
    var r = slides[ovSel].getBoundingClientRect();
    if (r.top < 0 || r.bottom > vh()) stage.scrollTop += r.top - vh() / 3;
  }
  function openOverview() {
    closeZoom();
    closeOverlays();
    deck.overview = true;
    document.body.classList.add("overview");
    layout();
    show();
    selectTile(deck.index);
  }
  function closeOverview(go) {
    deck.overview = false;
    document.body.classList.remove("overview");
    slides.forEach(function (s) { s.style.transform = ""; s.classList.remove("sel"); });
    stage.scrollTop = 0;
    layout();
    if (go) deck.go(ovSel, 0); else show();
  }
  deck.openOverview = openOverview;
  deck.closeOverview = closeOverview;

  /* ------------------------------------------------------- presenter view -- */

  var pv = null, t0 = Date.now();
  function buildPresenter() {
    document.body.classList.add("presenter");
    pv = el("div", "", '<div class="p-top"><span class="p-count"></span>' +
      '<button type="button" class="p-timer" title="Elapsed time; a click (or r) restarts it">00:00</button>' +
      '<span class="p-clock"></span></div>' +
      '<div class="p-cur"></div><div class="p-side"><div class="p-label">Next</div><div class="p-next">' +
      '<div class="p-next-stage"></div></div><div class="p-label">Notes</div><div class="p-notes"></div></div>');
    pv.id = "presenter";
    document.body.insertBefore(pv, document.body.firstChild);
    $(".p-timer", pv).addEventListener("click", function () { t0 = Date.now(); tick(); });
    setInterval(tick, 250);
    tick();
  }
  function greet() {
    /* Opened at a slide (index.html?presenter#12, as `p` does): the audience comes here.
       Opened without one: start where the audience is. */
    if (/^#\d/.test(location.hash)) tell({ kind: "go", index: deck.index, step: deck.step });
    else tell({ kind: "hello" });
  }
  function pad(n) { return ("0" + n).slice(-2); }
  function tick() {
    var s = Math.floor((Date.now() - t0) / 1000), h = Math.floor(s / 3600);
    $(".p-timer", pv).textContent = (h ? h + ":" : "") + pad(Math.floor(s / 60) % 60) + ":" + pad(s % 60);
    var d = new Date();
    $(".p-clock", pv).textContent = pad(d.getHours()) + ":" + pad(d.getMinutes());
  }
  function placeNext() {
    var box = $(".p-next", pv), st = $(".p-next-stage", pv), r = box.getBoundingClientRect();
    var k = Math.min(r.width / W, r.height / H);
    st.style.transform = "translate(" + (r.width - W * k) / 2 + "px," + (r.height - H * k) / 2 + "px) scale(" + k + ")";
  }
  function showPresenter() {
    if (!pv) return;
    var n = stepsOf(deck.index);
    $(".p-count", pv).textContent = "Slide " + (deck.index + 1) + " / " + slides.length +
      (n > 1 ? " \u00b7 step " + (deck.step + 1) + " / " + n : "");
    var ni = deck.index, ns = deck.step + 1;
    if (ns >= n) { ni += 1; ns = 0; }
    var st = $(".p-next-stage", pv);
    st.innerHTML = "";
    if (ni < slides.length) {
      var c = slides[ni].cloneNode(true);
      c.removeAttribute("id");
      c.classList.add("current");
      c.classList.remove("sel");
      $$("video", c).forEach(function (v) { v.removeAttribute("autoplay"); v.preload = "none"; v.pause(); });
      showSteps(c, ns);
      st.appendChild(c);
      st.setAttribute("data-next", (ni + 1) + "." + (ns + 1));
    } else {
      st.appendChild(el("div", "p-end", "End of the deck"));
      st.setAttribute("data-next", "end");
    }
    var notes = $("aside.notes", slides[deck.index]);
    $(".p-notes", pv).innerHTML = notes ? notes.innerHTML : '<p class="none">No notes for this slide.</p>';
  }

  /* ------------------------------------------------------------- handout -- */

  function buildHandout() {
    /* Before each multi-step slide, a copy per earlier step: printed, every step is a page. */
    slides.forEach(function (s) {
      var n = +(s.getAttribute("data-steps") || 1), num = $("footer .num", s);
      if (n < 2) return;
      var label = num ? num.textContent : "";
      for (var k = 0; k < n - 1; k++) {
        var c = s.cloneNode(true);
        c.removeAttribute("id");
        c.classList.add("handout-copy");
        c.classList.remove("current");
        $$(".fig", c).forEach(function (f) {
          var imgs = $$(".frames img.step", f), j = Math.min(k, imgs.length - 1);
          imgs.forEach(function (im, m) { im.classList.toggle("last", m === j); });
          $$(".dots i", f).forEach(function (d, m) { d.classList.toggle("last", m === j); });
        });
        var cn = $("footer .num", c);
        if (cn) cn.textContent = label + " \u00b7 step " + (k + 1) + "/" + n;
        s.parentNode.insertBefore(c, s);
      }
      $$(".dots i", s).forEach(function (d, m) { d.classList.toggle("last", m === n - 1); });
      if (num) num.textContent = label + " \u00b7 step " + n + "/" + n;
    });
    document.body.classList.add("handout");
  }

  /* ---------------------------------------------------------------- input -- */

  function onKey(e) {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    var t = e.target;
    if (t && (t.tagName === "INPUT" && t.type !== "range" || t.tagName === "TEXTAREA")) {
      if (e.key === "Escape") { closeOverlays(); e.preventDefault(); }
      return;  // typing a slide number, or a focused scrubber
    }
    var k = e.key;
    if (deck.blackout) {
      if (k === "b" || k === "B" || k === "." || k === "Escape") { setBlack(false); e.preventDefault(); }
      return;
    }
    if (help.classList.contains("open") && (k === "Escape" || k === "?")) { closeOverlays(); e.preventDefault(); return; }
    if (deck.overview) {
      var cols = placeOverview.cols || 4;
      switch (k) {
        case "ArrowRight": selectTile(ovSel + 1); break;
        case "ArrowLeft": selectTile(ovSel - 1); break;
        case "ArrowDown": selectTile(ovSel + cols); break;
        case "ArrowUp": selectTile(ovSel - cols); break;
        case "Home": selectTile(0); break;
        case "End": selectTile(slides.length - 1); break;
        case "Enter": case "Escape": case "o": case "O": case " ": closeOverview(true); break;
        default: return;
      }
      e.preventDefault();
      return;
    }
    if (deck.zoomed && (k === "Escape" || k === "z" || k === "Z")) { closeZoom(); e.preventDefault(); return; }
    switch (k) {
      case "ArrowRight": case "ArrowDown": case "PageDown": case "Enter": deck.next(); break;
      case " ": case "Spacebar": if (e.shiftKey) deck.prev(); else deck.next(); break;
      case "ArrowLeft": case "ArrowUp": case "PageUp": case "Backspace": deck.prev(); break;
      case "Home": deck.go(0, 0); break;
      case "End": deck.go(slides.length - 1, "last"); break;
      case "o": case "O": openOverview(); break;
      case "g": case "G": openGoto(); break;
      case "?": toggleHelp(); break;
      case "b": case "B": case ".": setBlack(true); break;
      case "p": case "P": if (!PRESENTER) openPresenter(); break;
      case "z": case "Z": openZoom($(".fig", slides[deck.index])); break;
      case "k": case "K": toggleVideo(); break;
      case "r": case "R": if (PRESENTER) { t0 = Date.now(); tick(); } break;
      case "Escape": closeOverlays(); break;
      case "f": case "F":
        if (document.fullscreenElement) document.exitFullscreen();
        else if (document.documentElement.requestFullscreen) document.documentElement.requestFullscreen();
        break;
      default: return;
    }
    e.preventDefault();
  }
  document.addEventListener("keydown", onKey);

  document.addEventListener("click", function (e) {
    var t = e.target;
    if (!t.closest) return;
    if (t.closest(".overlay.open, #zoom, #presenter .p-top, .vctl, a, button, input, label")) return;
    if (deck.blackout) { setBlack(false); return; }
    if (deck.overview) {
      var tile = t.closest("#stage > .slide");
      if (tile) { ovSel = slides.indexOf(tile); closeOverview(true); }
      return;
    }
    if (t.closest("#presenter .p-next")) { deck.next(); return; }
    if (t.closest("video")) return;  // the video's own click: pause / play
    var fig = t.closest("#stage .fig");
    if (fig) { openZoom(fig); return; }
    if (PRESENTER && !t.closest("#stage")) return;
    if (e.clientX < vw() / 3) deck.prev(); else deck.next();
  });

  var touch = null;  // swipe left / right to move; vertical movement scrolls the slide
  document.addEventListener("touchstart", function (e) {
    touch = e.touches.length === 1 ? { x: e.touches[0].clientX, y: e.touches[0].clientY, t: Date.now() } : null;
  }, { passive: true });
  document.addEventListener("touchend", function (e) {
    if (!touch || deck.overview || e.changedTouches.length !== 1) { touch = null; return; }
    var dx = e.changedTouches[0].clientX - touch.x, dy = e.changedTouches[0].clientY - touch.y;
    touch = null;
    if (Math.abs(dx) > 40 && Math.abs(dx) > 1.5 * Math.abs(dy)) {
      if (e.target.closest && e.target.closest(".vseek, .eq.scroll")) return;  // scrubbing, or scrolling a wide equation
      if (dx < 0) deck.next(); else deck.prev();
    }
  }, { passive: true });

  function fromHash() {
    var m = /^#(\d+)(?:\.(\d+))?$/.exec(location.hash);
    if (m) deck.go(+m[1] - 1, m[2] ? +m[2] - 1 : 0, true); else deck.go(0, 0, true);
  }
  window.addEventListener("hashchange", fromHash);
  var pending = false;
  window.addEventListener("resize", function () {
    if (pending) return;
    pending = true;
    requestAnimationFrame(function () { pending = false; layout(); });
  });
  window.addEventListener("beforeprint", function () {
    deck.printing = true;
    closeZoom();
    deck.mode = "";  // force a fixed-size re-fit of every page
    layout(true);
  });
  window.addEventListener("afterprint", function () { deck.printing = false; layout(true); });

  /* ---------------------------------------------------------------- start -- */

  if (PRESENTER) buildPresenter();
  deck.mode = chooseMode();
  document.body.classList.toggle("flow", deck.mode === "flow");
  placeStage();
  fromHash();
  var fonts = document.fonts && document.fonts.ready ? document.fonts.ready : Promise.resolve();
  fonts.then(function () {
    fitAll();
    if (HANDOUT) buildHandout();
    placeStage();
    show();
    if (PRESENTER) greet();
    deck.ready = true;
    document.body.setAttribute("data-ready", "1");
  });
})();
