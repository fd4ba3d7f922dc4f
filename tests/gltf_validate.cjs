// Run the Khronos glTF validator (npm gltf-validator) on one file and print its JSON report.
// Usage: node tests/gltf_validate.cjs FILE.glb   (exit 0 when the report was produced)
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

const file = process.argv[2];
const bytes = new Uint8Array(fs.readFileSync(file));
validator
  .validateBytes(bytes, { uri: path.basename(file), maxIssues: 100 })
  .then((report) => {
    process.stdout.write(JSON.stringify(report));
  })
  .catch((err) => {
    process.stderr.write(String(err));
    process.exit(3);
  });
