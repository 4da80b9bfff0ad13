// The page imports the project's own .wgsl files from ../src/bhraster with `?raw` (one shader source
// for Python and browser); `base: "./"` makes dist/ work from any folder.
import { defineConfig } from "vite";

export default defineConfig({
  base: "./",
  server: { fs: { allow: [".."] } },
  build: { target: "es2022", outDir: "dist", emptyOutDir: true },
});
