import { defineConfig } from 'vite';

// Relative asset paths: the server serves the built page from its web root.
export default defineConfig({
  base: './',
  build: { outDir: 'dist', emptyOutDir: true, chunkSizeWarningLimit: 1200 },
});
