"""The web page's data: ray tables and scenes exported in a browser format (export.py, gltf.py), and the
local server of the built page (serve.py). The page itself is the TypeScript project in web/ at the
repository root; it loads the package's own .wgsl files."""
