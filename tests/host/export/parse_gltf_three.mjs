// Parses a .gltf with three.js's GLTFLoader (as a three.js viewer would) and prints the spot lights and cameras it
// builds, in three's world (y up), as one JSON line.
// Usage: LIGHTCAP_NPM_TOOLS=DIR node parse_gltf_three.mjs FILE.gltf
import { readFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';

const tools = process.env.LIGHTCAP_NPM_TOOLS + '/node_modules/three/';
const THREE = await import(pathToFileURL(tools + 'build/three.module.js'));
const { GLTFLoader } = await import(pathToFileURL(tools + 'examples/jsm/loaders/GLTFLoader.js'));
const text = readFileSync(process.argv[2], 'utf8');
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(text, '', resolve, reject));
gltf.scene.updateMatrixWorld(true);
const lights = [];
const cameras = [];
gltf.scene.traverse((o) => {
  if (o.isSpotLight) {
    const p = new THREE.Vector3().setFromMatrixPosition(o.matrixWorld);
    const t = new THREE.Vector3().setFromMatrixPosition(o.target.matrixWorld);
    const d = t.sub(p).normalize();
    lights.push({ name: o.name, position: p.toArray(), direction: d.toArray(), intensity: o.intensity,
                  angle: o.angle, penumbra: o.penumbra });
  }
  if (o.isCamera) cameras.push({ name: o.name, fov: o.fov, aspect: o.aspect });
});
console.log(JSON.stringify({ lights, cameras }));
