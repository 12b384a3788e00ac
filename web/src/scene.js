// The 3-D view: one three.js group per layer of the report, z up (ENU), orbit controls.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DRenderer, CSS2DObject } from 'three/addons/renderers/CSS2DRenderer.js';

/** Blue → cyan → yellow → red, t in [0, 1] (the heat map of the paper's Fig. 2 and 7). */
export function heat(t) {
  const c = new THREE.Color();
  c.setHSL((1 - Math.min(1, Math.max(0, t))) * 0.66, 1, 0.5);
  return c;
}

function pointsLayer(flat, size, colourOf) {
  const geometry = new THREE.BufferGeometry();
  const positions = new Float32Array(flat);
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  const colours = new Float32Array(positions.length);
  for (let i = 0; i < positions.length; i += 3) colourOf(positions[i + 2]).toArray(colours, i);
  geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  return new THREE.Points(geometry, new THREE.PointsMaterial({ size, vertexColors: true, sizeAttenuation: true }));
}

function polyline(points, colour) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  return new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colour }));
}

function label(text, className, position) {
  const div = document.createElement('div');
  div.className = className;
  div.textContent = text;
  const object = new CSS2DObject(div);
  object.position.copy(position);
  return object;
}

const vec = (a) => new THREE.Vector3(a[0], a[1], a[2]);

/** Sorties' colours, apart from the other layers' and from each other (Okabe-Ito). */
export const SORTIE_COLOURS = ['#56b4e9', '#cc79a7', '#009e73', '#f0e442', '#d55e00', '#0072b2', '#e69f00', '#b0b0ff'];

/** A route's line and labels: `start` (when given) at its first waypoint, then its NBVs in
 * visiting order, each `prefix` + its place. */
function routeGroup(waypoints, colour, prefix, start) {
  const group = new THREE.Group();
  const points = waypoints.map((w) => vec(w.position));
  group.add(polyline(points, new THREE.Color(colour)));
  if (start) group.add(label(start, 'route-label', points[0]));
  let visit = 0;
  waypoints.forEach((w, i) => {
    if (w.nbv !== null && w.nbv !== undefined) group.add(label(`${prefix}${++visit}.`, 'route-label', points[i]));
  });
  return group;
}

/** Builds every layer from the report data; returns [{key, name, colour, count, object}]. */
export function buildLayers(data) {
  const layers = [];
  const add = (key, name, colour, count, object, visible = true) => {
    object.name = key;
    object.visible = visible;
    layers.push({ key, name, colour, count, object });
  };

  const cloud = data.cloud ?? [];
  if (cloud.length) {
    let zMin = Infinity, zMax = -Infinity;
    for (let i = 2; i < cloud.length; i += 3) { zMin = Math.min(zMin, cloud[i]); zMax = Math.max(zMax, cloud[i]); }
    const span = zMax - zMin || 1;
    const base = new THREE.Color('#cfd6e4'), top = new THREE.Color('#4f8cff');
    add('cloud', 'Point cloud', '#8fb0ff', data.counts?.cloud ?? cloud.length / 3,
      pointsLayer(cloud, data.point_size ?? 0.15, (z) => base.clone().lerp(top, (z - zMin) / span)));
  }
  if (data.colliders?.length) {
    const colour = new THREE.Color('#ff5ad1');
    add('colliders', 'Collider cloud', '#ff5ad1', data.counts?.colliders ?? data.colliders.length / 3,
      pointsLayer(data.colliders, (data.point_size ?? 0.15) * 1.3, () => colour), false);
  }
  if (data.particles?.length) {
    const colour = new THREE.Color('#7dffb0');
    add('particles', 'Particles (sample)', '#7dffb0', data.counts?.particles ?? data.particles.length / 3,
      pointsLayer(data.particles, (data.point_size ?? 0.15) * 0.8, () => colour), false);
  }

  const cells = data.gain?.cells ?? [];
  if (cells.length) {
    const size = data.gain.cell_size > 0 ? data.gain.cell_size : 1;
    const box = new THREE.BoxGeometry(size * 0.9, size * 0.9, size * 0.9);
    const material = new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.55, depthWrite: false });
    const mesh = new THREE.InstancedMesh(box, material, cells.length);
    const maxCount = Math.max(...cells.map((c) => c[3])) || 1;
    const m = new THREE.Matrix4();
    cells.forEach((c, i) => {
      mesh.setMatrixAt(i, m.makeTranslation(c[0], c[1], c[2]));
      mesh.setColorAt(i, heat(c[3] / maxCount));
    });
    add('gain', 'Information gain', '#ffcc00', cells.length, mesh);
  }

  const nbvs = data.nbvs ?? [];
  if (nbvs.length) {
    const group = new THREE.Group();
    const maxGain = Math.max(...nbvs.map((n) => n.gain ?? 0)) || 1;
    const sphere = new THREE.SphereGeometry(data.marker_size ?? 0.6, 16, 12);
    for (const n of nbvs) {
      const p = vec(n.view.position);
      const marker = new THREE.Mesh(sphere, new THREE.MeshBasicMaterial({ color: heat((n.gain ?? 0) / maxGain) }));
      marker.position.copy(p);
      marker.userData = { rank: n.rank, gain: n.gain };
      marker.name = 'nbv';
      group.add(marker);
      const yaw = n.view.yaw ?? 0;
      group.add(new THREE.ArrowHelper(new THREE.Vector3(Math.cos(yaw), Math.sin(yaw), 0), p, (data.marker_size ?? 0.6) * 4, 0xffb020));
      if (n.gap) group.add(polyline([p, vec(n.gap)], 0xffb020));
      group.add(label(`#${n.rank} · ${formatGain(n.gain)}`, 'nbv-label', p.clone().add(new THREE.Vector3(0, 0, (data.marker_size ?? 0.6) * 2))));
    }
    add('nbvs', 'Next best views', '#ffb020', nbvs.length, group);
  }

  // A plan over several batteries (route.json's "sorties"): one layer per sortie, each in its
  // colour, its NBVs numbered `S<sortie>·<visit>.`; else the one route.
  const sorties = data.route?.sorties ?? [];
  if (sorties.length > 1) {
    sorties.forEach((s, k) => {
      const colour = SORTIE_COLOURS[k % SORTIE_COLOURS.length];
      add(`sortie-${k + 1}`, `Sortie ${k + 1} (${Math.round(s.flight_time_s ?? 0)} s)`, colour, s.waypoints.length,
        routeGroup(s.waypoints, colour, `S${k + 1}·`, k === 0 ? 'start' : null));
    });
  } else if (data.route?.waypoints?.length) {
    add('route', 'Planned route', '#36c5f0', data.route.waypoints.length, routeGroup(data.route.waypoints, '#36c5f0', '', 'start'));
  }

  const flown = data.trajectory ?? [];
  if (flown.length > 1) {
    add('trajectory', 'Flown trajectory', '#ffffff', flown.length, polyline(flown.map((s) => new THREE.Vector3(s[1], s[2], s[3])), 0xffffff));
  }

  const truth = data.ground_truth;
  if (truth?.vertices?.length && truth?.triangles?.length) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(truth.vertices), 3));
    geometry.setIndex(truth.triangles);
    geometry.computeVertexNormals();
    const mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ color: 0x9aa4b2, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false }));
    add('truth', 'Ground truth', '#9aa4b2', truth.triangles.length / 3, mesh, !cloud.length);
  }
  return layers;
}

export function formatGain(g) {
  return Number.isFinite(g) ? (Math.abs(g) >= 100 ? g.toFixed(0) : g.toPrecision(3)) : '–';
}

/** The renderer, camera and controls in `container`; `setLayers` swaps the scene content. */
export class View {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.renderer.setClearColor(0x10141c);
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    Object.assign(this.labels.domElement.style, { position: 'absolute', top: '0', left: '0', pointerEvents: 'none' });
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.scene.add(new THREE.AmbientLight(0xffffff, 1.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(0.3, 0.5, 1);
    this.scene.add(sun);
    this.content = new THREE.Group();
    this.scene.add(this.content);

    this.camera = new THREE.PerspectiveCamera(50, 1, 0.05, 1e5);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (!w || !h) return;
    this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  /** Replaces the content; frames the camera on the first call (keeps it on live updates). */
  setLayers(layers) {
    this.content.traverse((o) => { if (o.isCSS2DObject) o.element.remove(); });
    this.content.clear();
    for (const l of layers) this.content.add(l.object);
    if (!this.framed && layers.length) {
      this.frame();
      this.framed = true;
    }
    this.render();
  }

  frame() {
    const box = new THREE.Box3();
    for (const layer of this.content.children) if (layer.visible) box.expandByObject(layer);
    if (box.isEmpty()) return;
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1);
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).add(new THREE.Vector3(-0.9, -1.3, 0.9).normalize().multiplyScalar(radius * 1.6));
    this.camera.near = radius / 500;
    this.camera.far = radius * 50;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
  }
}
