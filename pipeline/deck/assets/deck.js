/* The deck's navigation: one slide at a time, multi-step figures as steps of a slide.
   Keys: Right/Down/Space/PageDown/Enter next, Left/Up/PageUp/Backspace/Shift+Space previous,
   Home/End first/last slide, F full screen.  URL: #12 is slide 12, #12.3 its third step. */
(function () {
  "use strict";
  var W = 1280, H = 720;
  var stage = document.getElementById("stage");
  var slides = Array.prototype.slice.call(document.querySelectorAll("#stage > .slide"));
  var deck = window.deck = { index: 0, step: 0, count: slides.length, ready: false, slides: slides };

  function stepsOf(i) { return +(slides[i].getAttribute("data-steps") || 1); }

  function fitFigure(fig) {
    var box = fig.querySelector(".box"), frames = fig.querySelector(".frames");
    if (!box || !frames) return;
    var ar = +(frames.getAttribute("data-aspect") || 16 / 9);
    fig.style.flex = ""; box.style.flex = "";
    frames.style.width = "0px"; frames.style.height = "0px";
    var w = box.clientWidth, h = box.clientHeight;
    if (w <= 0 || h <= 0) return;
    var fw = Math.min(w, h * ar);
    frames.style.width = Math.floor(fw) + "px";
    frames.style.height = Math.floor(fw / ar) + "px";
    // shrink the figure to its picture so the caption sits right under it
    box.style.flex = "none"; fig.style.flex = "none";
  }

  function fitSlide(s) {
    s.classList.add("measure");
    var content = s.querySelectorAll(".body > .content, .divider .content");
    Array.prototype.forEach.call(content, function (c) {
      c.style.fontSize = "";
      var base = parseFloat(getComputedStyle(c).fontSize), scale = 1;
      function over() { return c.scrollHeight > c.clientHeight + 1 || c.scrollWidth > c.clientWidth + 1; }
      while (over() && scale > 0.56) { scale -= 0.04; c.style.fontSize = (base * scale) + "px"; }
      Array.prototype.forEach.call(c.querySelectorAll(".eq"), function (eq) {
        var m = eq.querySelector("math");
        if (!m) return;
        eq.style.fontSize = "";
        var k = 1;
        while (eq.scrollWidth > eq.clientWidth + 1 && k > 0.5) { k -= 0.05; eq.style.fontSize = (k * 100) + "%"; }
      });
    });
    Array.prototype.forEach.call(s.querySelectorAll(".fig"), fitFigure);
    s.classList.remove("measure");
  }

  function scaleStage() {
    var k = Math.min(window.innerWidth / W, window.innerHeight / H);
    var x = (window.innerWidth - W * k) / 2, y = (window.innerHeight - H * k) / 2;
    stage.style.transform = "translate(" + x + "px," + y + "px) scale(" + k + ")";
  }

  function show() {
    var cur = slides[deck.index];
    slides.forEach(function (s, i) { s.classList.toggle("current", i === deck.index); });
    Array.prototype.forEach.call(cur.querySelectorAll(".fig"), function (f) {
      var n = +(f.getAttribute("data-steps") || 1), k = Math.min(deck.step, n - 1);
      Array.prototype.forEach.call(f.querySelectorAll(".frames img.step"), function (im, j) {
        im.classList.toggle("on", j === k);
      });
      Array.prototype.forEach.call(f.querySelectorAll(".dots i"), function (d, j) {
        d.classList.toggle("on", j === k);
      });
    });
    Array.prototype.forEach.call(document.querySelectorAll("video"), function (v) {
      if (cur.contains(v)) {
        if (v.paused) { try { v.currentTime = 0; } catch (e) { /* not loaded yet */ } v.play().catch(function () {}); }
      } else if (!v.paused) { v.pause(); }
    });
    document.body.setAttribute("data-slide", deck.index + 1);
    document.body.setAttribute("data-step", deck.step + 1);
    var hash = "#" + (deck.index + 1) + (deck.step ? "." + (deck.step + 1) : "");
    if (location.hash !== hash) { try { history.replaceState(null, "", hash); } catch (e) { /* file: quirks */ } }
  }

  deck.go = function (i, step) {
    i = Math.max(0, Math.min(slides.length - 1, i | 0));
    var n = stepsOf(i);
    deck.index = i;
    deck.step = step === "last" ? n - 1 : Math.max(0, Math.min(n - 1, step | 0));
    show();
  };
  deck.next = function () {
    if (deck.step < stepsOf(deck.index) - 1) deck.go(deck.index, deck.step + 1);
    else if (deck.index < slides.length - 1) deck.go(deck.index + 1, 0);
  };
  deck.prev = function () {
    if (deck.step > 0) deck.go(deck.index, deck.step - 1);
    else if (deck.index > 0) deck.go(deck.index - 1, "last");
  };

  document.addEventListener("keydown", function (e) {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    switch (e.key) {
      case "ArrowRight": case "ArrowDown": case "PageDown": case "Enter": deck.next(); break;
      case " ": case "Spacebar": if (e.shiftKey) deck.prev(); else deck.next(); break;
      case "ArrowLeft": case "ArrowUp": case "PageUp": case "Backspace": deck.prev(); break;
      case "Home": deck.go(0, 0); break;
      case "End": deck.go(slides.length - 1, "last"); break;
      case "f": case "F":
        if (document.fullscreenElement) document.exitFullscreen();
        else if (document.documentElement.requestFullscreen) document.documentElement.requestFullscreen();
        break;
      default: return;
    }
    e.preventDefault();
  });
  document.addEventListener("click", function (e) {
    if (e.target.closest && e.target.closest("video, a")) return;
    if (e.clientX < window.innerWidth / 3) deck.prev(); else deck.next();
  });

  function fromHash() {
    var m = /^#(\d+)(?:\.(\d+))?$/.exec(location.hash);
    if (m) deck.go(+m[1] - 1, m[2] ? +m[2] - 1 : 0); else deck.go(0, 0);
  }
  window.addEventListener("hashchange", fromHash);
  window.addEventListener("resize", scaleStage);
  window.addEventListener("beforeprint", function () { slides.forEach(fitSlide); });

  scaleStage();
  fromHash();
  var fonts = document.fonts && document.fonts.ready ? document.fonts.ready : Promise.resolve();
  fonts.then(function () {
    slides.forEach(fitSlide);
    deck.ready = true;
    document.body.setAttribute("data-ready", "1");
  });
})();
