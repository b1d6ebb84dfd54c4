/* The deck's 3D views: `3` (or the figure's 3D button) swaps the current step's image for the same
   scene in three.js: drag to orbit, wheel or pinch to zoom, right-drag to pan, `0` (or ⟲) back to
   the slide's camera, `3` or Esc closes.  The model of each step is models/<id>/stepK.js, a classic
   script holding the exported scene (pipeline/deck/export.py: GLB in base64, camera, lights,
   materials, floor, labels); three.js is js/three-viewer.js (window.DeckThree).  Both are loaded
   with <script> tags on first use: the page opens from file://, where fetch and module imports fail. */
(function () {
  "use strict";
  var deck = window.deck;
  if (!deck) return;
  var BUNDLE = "js/three-viewer.js";
  // The render's studio: environment radiance 0.85 from everywhere, key irradiance twice the
  // environment's (pipeline/render/scene.py); LIGHT scales both to three.js's units.
  var LIGHT = 1.45;
  var loading = {};
  var view = null;
  var api = deck.view3d = { open: open, close: close, toggle: toggle, reset: reset, ready: false, error: null,
    key: null, camera: cameraState, render: function () { if (view && view.draw) view.draw(); } };

  function load(src) {
    if (!loading[src]) {
      loading[src] = new Promise(function (resolve, reject) {
        var s = document.createElement("script");
        s.src = src;
        s.onload = resolve;
        s.onerror = function () { delete loading[src]; reject(new Error("cannot load " + src)); };
        document.head.appendChild(s);
      });
    }
    return loading[src];
  }
  function current() { return deck.slides[deck.index]; }
  function figOf(slide) { return slide ? slide.querySelector(".fig[data-models]") : null; }
  function srcFor(fig, step) {
    var m = fig.getAttribute("data-models").split("|");
    return m[Math.min(step, m.length - 1)];
  }
  function keyOf(src) {  // models/part1/x/step2.js -> part1/x#2
    var m = /^models\/(.+)\/step(\d+)\.js$/.exec(src);
    return m ? m[1] + "#" + m[2] : src;
  }

  function toggle() { if (view) close(); else open(); }

  function open(fig) {
    fig = fig || figOf(current());
    if (!fig) return false;
    close();
    var frames = fig.querySelector(".frames");
    var box = document.createElement("div");
    box.className = "view3d";
    box.innerHTML = '<div class="v3msg">Loading the 3D view\u2026</div><div class="v3bar">' +
      '<button type="button" class="v3reset" title="Back to the slide\u2019s view (0)" aria-label="Reset the view">\u27f2</button>' +
      '<button type="button" class="v3close" title="Close the 3D view (3 or Esc)" aria-label="Close the 3D view">\u00d7</button></div>' +
      '<div class="v3hint">drag: turn \u00b7 wheel: zoom \u00b7 right-drag: move \u00b7 0: reset \u00b7 3: close</div>';
    frames.appendChild(box);
    fig.classList.add("in3d");
    view = { fig: fig, box: box, key: null };
    api.ready = false;
    api.error = null;
    box.querySelector(".v3reset").addEventListener("click", function (e) { e.stopPropagation(); reset(); });
    box.querySelector(".v3close").addEventListener("click", function (e) { e.stopPropagation(); close(); });
    ["click", "touchend"].forEach(function (ev) { box.addEventListener(ev, function (e) { e.stopPropagation(); }); });
    var mine = view;
    load(BUNDLE).then(function () { if (view === mine) return showStep(deck.step); }).catch(fail);
    return true;
  }

  function fail(err) {
    api.error = String(err && err.message || err);
    if (!view) return;
    var msg = view.box.querySelector(".v3msg");
    msg.textContent = /three-viewer/.test(api.error)
      ? "No 3D views in this build: three.js was not installed when the deck was built (see the build's log)."
      : "The 3D view could not be shown: " + api.error;
    msg.style.display = "";
  }

  function showStep(step) {
    if (!view) return null;
    var src = srcFor(view.fig, step), key = keyOf(src), mine = view;
    if (view.key === key) return null;
    view.key = key;
    api.ready = false;
    return load(src).then(function () {
      if (view !== mine || view.key !== key) return null;
      var model = (window.DeckModels || {})[key];
      if (!model) throw new Error("model " + key + " is missing from " + src);
      return build(model, key);
    }).catch(fail);
  }

  function decode(b64) {
    var bin = atob(b64), n = bin.length, buf = new Uint8Array(n);
    for (var i = 0; i < n; i++) buf[i] = bin.charCodeAt(i);
    return buf.buffer;
  }

  function material(T, m) {
    // the GLB's vertex colours where the shape has its own, else the material's colour
    var p = m.vertex_colours ? { vertexColors: true, side: T.DoubleSide }
      : { color: new T.Color(m.colour_hex || "#888888"), side: T.DoubleSide };
    if (m.kind === "matte") { p.roughness = 1; p.metalness = 0; }
    else if (m.kind === "metal") { p.roughness = Math.max(0.05, m.roughness); p.metalness = 1; }
    else if (m.kind === "glass") { p.roughness = 0.05; p.metalness = 0; p.transparent = true; p.opacity = 0.3; p.depthWrite = false; }
    else if (m.kind === "shell") { p.roughness = 0.2; p.metalness = 0; p.transparent = true; p.depthWrite = false; }
    else { p.roughness = Math.sqrt(Math.max(0.02, m.roughness)); p.metalness = 0; }
    // see-through surfaces (the GLB's vertex colours already carry the opacity as their alpha)
    if (m.opacity < 1) {
      p.transparent = true;
      p.depthWrite = false;
      if (!m.vertex_colours) p.opacity = Math.min(p.opacity || 1, m.opacity);
    }
    return new T.MeshStandardMaterial(p);
  }

  function build(model, key) {
    var D = window.DeckThree, T = D.THREE, S = model.scene, box = view.box, mine = view;
    return new Promise(function (resolve, reject) {
      new D.GLTFLoader().parse(decode(model.glb), "", function (gltf) {
        if (view !== mine || view.key !== key) { resolve(null); return; }
        teardown(mine);
        var scene = new T.Scene();
        scene.background = new T.Color(S.lights.environment.background_srgb);
        var r = S.bounds.radius, byNode = {};
        S.materials.forEach(function (m) { byNode[m.node.slice(0, 3)] = m; });
        gltf.scene.traverse(function (o) {
          if (!o.isMesh) return;
          var tag = ((o.name || "") + " " + (o.parent ? o.parent.name || "" : "")).match(/(\d{3})_/);
          var m = (tag && byNode[tag[1]]) || { kind: "plastic", roughness: 0.25, opacity: 1, vertex_colours: true };
          o.material = material(T, m);
          o.castShadow = m.kind !== "shell" && m.kind !== "glass" && m.opacity >= 0.5;
          o.renderOrder = o.material.transparent ? 1 : 0;
        });
        scene.add(gltf.scene);
        // the studio: a uniform environment (hemisphere, for shape) and the key soft box (a shadowing sun)
        var hemi = new T.HemisphereLight(0xffffff, 0xc8c4bc, 1.6 * LIGHT);  // brighter than 0.85: no path-traced bounce
        hemi.position.set(0, 0, 1);  // the sky is +z (three's default is +y)
        scene.add(hemi);
        var k = S.lights.key, sun = new T.DirectionalLight(0xffffff, 1.7 * LIGHT);
        sun.position.fromArray(k.position);
        sun.target.position.fromArray(k.target);
        sun.castShadow = true;
        sun.shadow.mapSize.set(2048, 2048);
        var sc = sun.shadow.camera;
        sc.left = sc.bottom = -2.2 * r; sc.right = sc.top = 2.2 * r;
        sc.near = 0.01 * r; sc.far = new T.Vector3().fromArray(k.position).distanceTo(new T.Vector3().fromArray(k.target)) + 4 * r;
        sun.shadow.radius = 6;
        sun.shadow.bias = -0.0005;
        scene.add(sun, sun.target);
        if (S.floor.enabled) {  // a shadow catcher: only the shadows show, like the render's floor
          var fl = new T.Mesh(new T.CircleGeometry(S.floor.radius, 96), new T.ShadowMaterial({ opacity: 0.22 }));
          fl.position.fromArray(S.floor.centre);
          fl.receiveShadow = true;
          scene.add(fl);
        }
        var c = S.camera, aspect = c.aspect;
        var cam = new T.PerspectiveCamera(c.fov_y, aspect, 0.005 * r, 200 * r);
        cam.up.fromArray(c.up);
        cam.position.fromArray(c.position);
        cam.lookAt(new T.Vector3().fromArray(c.target));
        var canvasBox = document.createElement("div");
        canvasBox.className = "v3canvas";
        box.insertBefore(canvasBox, box.firstChild);
        var renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
        renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
        renderer.shadowMap.enabled = true;
        renderer.shadowMap.type = T.PCFSoftShadowMap;
        renderer.toneMapping = T.NeutralToneMapping;  // the render's soft knee: bright, hue kept
        canvasBox.appendChild(renderer.domElement);
        var labels = new D.CSS2DRenderer();
        labels.domElement.className = "v3labels";
        canvasBox.appendChild(labels.domElement);
        S.labels.forEach(function (lab) {
          var div = document.createElement("div");
          div.className = "v3label";
          div.innerHTML = lab.html || "";
          div.style.color = lab.colour;
          div.style.fontSize = (15 * lab.size).toFixed(1) + "px";
          var o = new D.CSS2DObject(div);
          o.position.fromArray(lab.at);
          scene.add(o);
        });
        var controls = new D.OrbitControls(cam, renderer.domElement);
        controls.target.fromArray(c.target);
        controls.update();
        controls.saveState();
        function size() {
          var w = box.clientWidth || 640, h = box.clientHeight || Math.round(w / aspect);
          renderer.setSize(w, h, false);
          renderer.domElement.style.width = "100%";
          renderer.domElement.style.height = "100%";
          labels.setSize(w, h);
          cam.aspect = w / h;
          cam.updateProjectionMatrix();
        }
        function draw() { renderer.render(scene, cam); labels.render(scene, cam); }
        controls.addEventListener("change", draw);
        mine.three = { scene: scene, camera: cam, controls: controls, renderer: renderer, labels: labels,
                       draw: draw, size: size, home: { position: c.position, target: c.target, up: c.up } };
        mine.draw = draw;
        mine.onresize = function () { size(); draw(); };
        window.addEventListener("resize", mine.onresize);
        size();
        draw();
        box.querySelector(".v3msg").style.display = "none";
        api.ready = true;
        api.key = key;
        resolve(key);
      }, function (err) { reject(err); });
    });
  }

  function teardown(v) {
    if (!v || !v.three) return;
    var t = v.three;
    window.removeEventListener("resize", v.onresize);
    t.controls.dispose();
    t.scene.traverse(function (o) {
      if (o.geometry) o.geometry.dispose();
      if (o.material) o.material.dispose();
    });
    t.renderer.dispose();
    if (t.renderer.forceContextLoss) t.renderer.forceContextLoss();
    var cb = v.box.querySelector(".v3canvas");
    if (cb) cb.remove();
    v.three = null;
    v.draw = null;
  }

  function close() {
    if (!view) return;
    teardown(view);
    view.fig.classList.remove("in3d");
    view.box.remove();
    view = null;
    api.ready = false;
    api.key = null;
  }

  function reset() {
    if (!view || !view.three) return;
    var t = view.three;
    t.controls.reset();
    t.camera.up.fromArray(t.home.up);
    t.camera.position.fromArray(t.home.position);
    t.controls.target.fromArray(t.home.target);
    t.controls.update();
    t.draw();
  }

  function cameraState() {
    if (!view || !view.three) return null;
    var t = view.three;
    return { position: t.camera.position.toArray(), target: t.controls.target.toArray(), up: t.camera.up.toArray(),
             fov: t.camera.fov, home: t.home };
  }

  // follow the deck: another step shows its model, another slide closes the view
  deck.onshow = function () {
    if (!view) return;
    if (!current().contains(view.fig) || deck.overview) { close(); return; }
    showStep(deck.step);
  };
  document.addEventListener("keydown", function (e) {
    if (e.altKey || e.ctrlKey || e.metaKey || deck.overview || deck.blackout) return;
    var t = e.target;
    if (t && (t.tagName === "INPUT" && t.type !== "range" || t.tagName === "TEXTAREA")) return;
    if (e.key === "3") { toggle(); e.preventDefault(); }
    else if (view && e.key === "0") { reset(); e.preventDefault(); }
    else if (view && e.key === "Escape") { close(); e.preventDefault(); e.stopImmediatePropagation(); }
  }, true);
  document.addEventListener("click", function (e) {
    var b = e.target.closest && e.target.closest(".v3d");
    if (!b) return;
    e.stopPropagation();
    var fig = b.closest(".fig");
    if (view && view.fig === fig) close(); else open(fig);
  }, true);
})();
