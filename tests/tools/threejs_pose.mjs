// Plays every animation of a .glb in three.js (npm three: GLTFLoader, AnimationMixer,
// SkinnedMesh), as a web page would, and prints what three.js puts where, so that the export
// tests can compare it with the clip that was exported:
//   node threejs_pose.mjs FILE.glb FPS
// prints JSON {bones, skinned_meshes, animations: [{name, duration, frames: [{t, joints: {name:
// [x, y, z]}, apexes: [[name, x, y, z], ...]}]}]}: at every t = k / FPS within the animation the
// world position of every bone, and the skinned position of every mesh vertex that lies on a
// joint in the rest pose (a bone's head or tip), named by that joint. Exits 2 only when the three
// package is not installed (the CTest test treats 2 as "skip"); 1 for bad arguments, a file that
// cannot be read and one three.js cannot parse.
import { readFileSync } from "node:fs";

const [file, fpsText] = process.argv.slice(2);
const fps = Number(fpsText);
if (!file || !(fps > 0)) {
  console.error("usage: node threejs_pose.mjs FILE.glb FPS");
  process.exit(1);
}
let THREE, GLTFLoader;
try {
  THREE = await import("three");
  ({ GLTFLoader } = await import("three/examples/jsm/loaders/GLTFLoader.js"));
} catch (e) {
  console.error(`threejs_pose: the three package is not installed (${e.message});` +
                " run scripts/install-deps.sh");
  process.exit(2);
}
let bytes;
try {
  bytes = readFileSync(file);
} catch (e) {
  console.error(`threejs_pose: cannot read ${file}: ${e.message}`);
  process.exit(1);
}
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve) => {
  new GLTFLoader().parse(buffer, "", resolve, (e) => {
    console.error(`threejs_pose: three.js cannot load ${file}: ${e.message ?? e}`);
    process.exit(1);
  });
});

const scene = gltf.scene;
const bones = [], meshes = [];
scene.traverse((o) => {
  if (o.isBone) bones.push(o);
  if (o.isSkinnedMesh) meshes.push(o);
});
const worldOf = (o) => o.getWorldPosition(new THREE.Vector3()).toArray();

// The rest pose is the file's node transforms, before any animation is applied.
scene.updateMatrixWorld(true);
const restJoints = bones.map((b) => [b.name, new THREE.Vector3(...worldOf(b))]);
const apexes = [];  // [mesh, vertex index, joint name]
for (const mesh of meshes) {
  const position = mesh.geometry.attributes.position;
  for (let i = 0; i < position.count; ++i) {
    const v = new THREE.Vector3().fromBufferAttribute(position, i);
    const on = restJoints.find(([, p]) => p.distanceTo(v) < 1e-5);
    if (on) apexes.push([mesh, i, on[0]]);
  }
}

const mixer = new THREE.AnimationMixer(scene);
const animations = [];
for (const clip of gltf.animations) {
  mixer.stopAllAction();
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;  // t = duration shows the last key, not the first again
  action.play();
  const frames = [];
  const count = Math.round(clip.duration * fps) + 1;
  for (let k = 0; k < count; ++k) {
    const t = k / fps;
    mixer.setTime(t);
    scene.updateMatrixWorld(true);
    const joints = {};
    for (const b of bones) joints[b.name] = worldOf(b);
    const skinned = apexes.map(([mesh, i, name]) => {
      mesh.skeleton.update();
      const v = mesh.getVertexPosition(i, new THREE.Vector3());
      return [name, ...mesh.localToWorld(v).toArray()];
    });
    frames.push({ t, joints, apexes: skinned });
  }
  animations.push({ name: clip.name, duration: clip.duration, frames });
}
console.log(JSON.stringify({ bones: bones.length, skinned_meshes: meshes.length, animations }));
