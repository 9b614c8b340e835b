// report.js - the 3D view of maskbake's report.html. Bundled with three.js into one IIFE at
// build time (CMake runs esbuild) and inlined into every page, so nothing is fetched when the
// page is viewed: the model and its textures come from the page's own #mb-files element, handed
// to GLTFLoader through a URL modifier that turns each file name into a data: URI.
//
// Modes: "full" (the glTF's own PBR material), "ao", "roughness", "metallic" (one channel of
// the map that carries it, as grey; the material's factor where it has no map). The page's
// state is on window.mbView for tests: {mode, ready, model, error, setMode(name)}.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const view = { mode: 'full', ready: false, error: null, setMode: () => {} };
window.mbView = view;

const status = document.getElementById('view-status');
const canvas = document.getElementById('mb-canvas');
const files = JSON.parse(document.getElementById('mb-files').textContent);

function fail(message) {
  view.error = String(message);
  if (status) status.textContent = 'the 3D view failed: ' + view.error;
  console.error('maskbake report: ' + view.error);
}

function bytesOf(name) {
  const text = atob(files[name].data);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) out[i] = text.charCodeAt(i);
  return out;
}

// Which map and channel shows each mode, and the factor when there is no map.
const channelOf = {
  ao: (m) => ({ map: m.aoMap, channel: 0, constant: 1 }),
  roughness: (m) => ({ map: m.roughnessMap, channel: 1, constant: m.roughness }),
  metallic: (m) => ({ map: m.metalnessMap, channel: 2, constant: m.metalness }),
};

const vertexShader = `
attribute vec2 mbUv;
varying vec2 vUv;
void main() {
  vUv = mbUv;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;
const fragmentShader = `
uniform sampler2D map;
uniform int channel;
uniform bool hasMap;
uniform float constant;
varying vec2 vUv;
void main() {
  float v = constant;
  if (hasMap) {
    vec4 t = texture2D(map, vUv);
    v = channel == 0 ? t.r : channel == 1 ? t.g : t.b;
  }
  gl_FragColor = vec4(vec3(v), 1.0); // the stored value as it is: the maps are linear data
}`;

function channelMaterial(mesh, mode) {
  const pick = channelOf[mode](mesh.userData.mbMaterial);
  const uvName = pick.map && pick.map.channel ? 'uv' + pick.map.channel : 'uv';
  const uv = mesh.geometry.getAttribute(uvName) || mesh.geometry.getAttribute('uv');
  if (uv) mesh.geometry.setAttribute('mbUv', uv);
  return new THREE.ShaderMaterial({
    vertexShader,
    fragmentShader,
    uniforms: {
      map: { value: pick.map || null },
      channel: { value: pick.channel },
      hasMap: { value: !!pick.map && !!uv },
      constant: { value: pick.constant },
    },
  });
}

function start() {
  const names = Object.keys(files);
  const modelName = names.find((n) => /\.(gltf|glb)$/.test(n));
  for (const b of document.querySelectorAll('#modes button')) b.disabled = !modelName;
  if (!modelName) { // a bake without the gltf output: the page says so, and there is nothing to wait for
    view.ready = true;
    view.model = false;
    return;
  }
  view.model = true;

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(canvas.width, canvas.height, false);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.toneMapping = THREE.ACESFilmicToneMapping; // a white base colour under light stays short of white
  renderer.toneMappingExposure = 0.8;
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x333333);
  // Lights only, no environment map: PMREM filtering an environment took most of the page's
  // start (over 10 s) in software WebGL (SwiftShader, the headless test's renderer). Metals
  // therefore look darker than in an engine; "metallic only" shows the map itself.
  scene.add(new THREE.HemisphereLight(0xdde4ee, 0x3a3632, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, 2, 1.5);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, canvas.width / canvas.height, 0.01, 1000);
  const controls = new OrbitControls(camera, canvas);
  const render = () => renderer.render(scene, camera);
  controls.addEventListener('change', render);

  const manager = new THREE.LoadingManager();
  manager.setURLModifier((url) => {
    const name = decodeURIComponent(url.split('/').pop());
    const f = files[name];
    return f ? 'data:' + f.type + ';base64,' + f.data : url;
  });
  const loader = new GLTFLoader(manager);
  const bytes = bytesOf(modelName);
  const data = modelName.endsWith('.glb') ? bytes.buffer : new TextDecoder().decode(bytes);
  loader.parse(data, '', (gltf) => {
    const root = gltf.scene;
    const meshes = [];
    root.traverse((o) => {
      if (!o.isMesh) return;
      o.userData.mbMaterial = o.material;
      meshes.push(o);
    });
    scene.add(root);
    // Frame the model: the camera looks at its box's centre from a distance that fits it.
    const box = new THREE.Box3().setFromObject(root);
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() * 0.5, 1e-6);
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov * 0.5));
    camera.position.copy(centre).add(new THREE.Vector3(0.6, 0.45, 1).normalize().multiplyScalar(distance));
    camera.near = distance / 100;
    camera.far = distance * 100;
    camera.updateProjectionMatrix();
    controls.target.copy(centre);
    controls.update();

    const cache = new Map();
    view.setMode = (mode) => {
      if (mode !== 'full' && !channelOf[mode]) throw new Error('unknown mode ' + mode);
      for (const mesh of meshes) {
        if (mode === 'full') {
          mesh.material = mesh.userData.mbMaterial;
          continue;
        }
        const key = mesh.uuid + mode;
        if (!cache.has(key)) cache.set(key, channelMaterial(mesh, mode));
        mesh.material = cache.get(key);
      }
      view.mode = mode;
      for (const b of document.querySelectorAll('#modes button')) b.classList.toggle('on', b.dataset.mode === mode);
      render();
    };
    for (const b of document.querySelectorAll('#modes button'))
      b.addEventListener('click', () => view.setMode(b.dataset.mode));
    render();
    const count = meshes.reduce((n, m) => n + (m.geometry.index ? m.geometry.index.count : m.geometry.attributes.position.count) / 3, 0);
    if (status) status.textContent = modelName + ': ' + count + ' triangles; drag to turn, wheel to zoom';
    view.ready = true;
    document.body.dataset.viewReady = '1';
  }, (e) => fail(e && e.message ? e.message : e));
}

try {
  start();
} catch (e) {
  fail(e && e.message ? e.message : e);
}
