// Bundled by esbuild (pipeline/deck/three.py) into three-viewer.js, a classic script that
// sets window.DeckThree: the deck opens from file://, where module imports from files fail.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { CSS2DRenderer, CSS2DObject } from "three/examples/jsm/renderers/CSS2DRenderer.js";

window.DeckThree = { THREE, OrbitControls, GLTFLoader, CSS2DRenderer, CSS2DObject };
