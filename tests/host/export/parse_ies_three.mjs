// Parses an IES file with three.js's IESLoader (as a three.js viewer would) and prints the profile it builds:
// the 180 samples of the vertical angle 0..180 deg (three normalises them to the peak) as one JSON line.
// Usage: LIGHTCAP_NPM_TOOLS=DIR node parse_ies_three.mjs FILE.ies
import { readFileSync } from 'node:fs';
import { pathToFileURL } from 'node:url';

const tools = process.env.LIGHTCAP_NPM_TOOLS + '/node_modules/three/';
const THREE = await import(pathToFileURL(tools + 'build/three.module.js'));
const { IESLoader } = await import(pathToFileURL(tools + 'examples/jsm/loaders/IESLoader.js'));
const loader = new IESLoader();
loader.type = THREE.FloatType;
const texture = loader.parse(readFileSync(process.argv[2], 'utf8'));
console.log(JSON.stringify({
  width: texture.image.width,
  height: texture.image.height,
  samples: Array.from(texture.image.data),
}));
