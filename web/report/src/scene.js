// The 3D replay: every robot and object from its URDF, placed by its SceneElement; the task
// frames o1/o2 as axes; the grasp as a marker on the tool frame. URDFs without visual geometry
// (the shipped ones have none) get simple shapes: a rod from each link to its child joints and
// a ball at each link's origin, so the arm's posture is still readable.

function matrixFromColumnMajor(THREE, m) {
  const M = new THREE.Matrix4();
  M.fromArray(m);  // three.js stores column-major, as the report data does
  return M;
}

function hasVisual(link) {
  let found = false;
  link.traverse(c => { if (c.isURDFVisual && c.children.length > 0) found = true; });
  return found;
}

function addStickFigure(THREE, robot, color) {
  const rodMat = new THREE.MeshStandardMaterial({ color, roughness: 0.6, metalness: 0.1 });
  const ballMat = new THREE.MeshStandardMaterial({ color: 0x333333, roughness: 0.5 });
  const ball = new THREE.SphereGeometry(0.025, 12, 8);
  for (const link of Object.values(robot.links)) {
    if (hasVisual(link)) continue;
    link.add(new THREE.Mesh(ball, ballMat));
    for (const child of link.children) {
      if (!child.isURDFJoint) continue;
      const p = child.position.clone();
      const len = p.length();
      if (len < 1e-6) continue;
      const rod = new THREE.Mesh(new THREE.CylinderGeometry(0.018, 0.018, len, 10), rodMat);
      rod.position.copy(p.clone().multiplyScalar(0.5));
      rod.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), p.clone().normalize());
      link.add(rod);
    }
  }
}

export function buildScene(THREE, OrbitControls, URDFLoader, container, data) {
  const width = Math.max(320, container.clientWidth || 640);
  const height = 420;
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width, height);
  container.append(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  // The robotics convention: z up.
  THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
  const camera = new THREE.PerspectiveCamera(45, width / height, 0.01, 100);
  camera.up.set(0, 0, 1);
  camera.position.set(-1.6, -2.2, 1.8);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(0.4, 0, 0.7);
  controls.update();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(2, -3, 5);
  scene.add(sun);
  const grid = new THREE.GridHelper(4, 20, 0xaaaaaa, 0xdddddd);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid);

  const loader = new URDFLoader();
  loader.parseCollision = false;
  // Meshes referenced by a URDF are not in the report (it is one offline file): skip them.
  loader.loadMeshCb = (path, manager, done) => done(null);
  const entities = data.scene.map((e, k) => {
    const robot = loader.parse(e.urdf);
    const holder = new THREE.Group();
    holder.matrixAutoUpdate = false;
    holder.add(robot);
    scene.add(holder);
    addStickFigure(THREE, robot, e.robot ? (k === 0 ? 0x4a78b5 : 0x6b9b4a) : 0xb58a4a);
    // world <- root_link is the SceneElement's location; the URDF root may sit above root_link.
    robot.updateMatrixWorld(true);
    const L = matrixFromColumnMajor(THREE, e.location);
    const root = robot.links[e.root_link];
    if (root && root !== robot) {
      const inv = new THREE.Matrix4().copy(root.matrixWorld).invert();
      L.multiply(inv);
    }
    holder.matrix.copy(L);
    holder.matrixWorldNeedsUpdate = true;
    return { spec: e, robot, holder };
  });
  const byName = Object.fromEntries(entities.map(x => [x.spec.name, x]));

  function frameObject(ref) {
    const ent = byName[ref.entity];
    if (!ent) return null;
    return ent.robot.frames[ref.frame] || ent.robot.links[ref.frame] || null;
  }
  const taskFrames = [];
  for (const t of data.tasks) {
    if (!t.feature) continue;
    for (const ref of [t.o1, t.o2]) {
      const f = frameObject(ref);
      if (!f) continue;
      const axes = new THREE.AxesHelper(0.12);
      axes.name = `${t.name}:${ref.entity}.${ref.frame}`;
      f.add(axes);
      taskFrames.push(axes);
    }
  }
  const graspMarker = new THREE.Mesh(new THREE.TorusGeometry(0.04, 0.008, 8, 24),
                                     new THREE.MeshStandardMaterial({ color: 0xe0a000 }));
  graspMarker.visible = false;
  scene.add(graspMarker);

  const replay = data.replay;
  function show(i) {
    const q = replay.q[i];
    const oq = replay.object_q[i] || [];
    for (const ent of entities) {
      const names = ent.spec.joints;
      const values = ent.spec.robot ? q : oq;
      for (let j = 0; j < names.length; ++j) {
        const v = values[ent.spec.offset + j];
        if (v !== undefined && ent.robot.joints[names[j]]) ent.robot.setJointValue(names[j], v);
      }
    }
    scene.updateMatrixWorld(true);
    const g = replay.grasp ? replay.grasp[i] : null;
    if (g) {
      const f = frameObject(g);
      if (f) {
        f.getWorldPosition(graspMarker.position);
        graspMarker.visible = true;
      }
    } else {
      graspMarker.visible = false;
    }
    render();
  }
  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);

  return {
    show,
    render,
    linkNames: () => entities.flatMap(x => Object.keys(x.robot.links).map(l => `${x.spec.name}/${l}`)),
    jointValue: qualified => {
      const dot = qualified.indexOf('.');
      const ent = byName[qualified.slice(0, dot)];
      const j = ent && ent.robot.joints[qualified.slice(dot + 1)];
      return j ? j.angle : null;
    },
    taskFrameNames: () => taskFrames.map(a => a.name),
  };
}
