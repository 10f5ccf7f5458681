import { defineConfig } from "vite";

// A static build the backend serves at "/": relative asset paths, no CDN, no
// runtime download. `npm run dev` proxies the API to a backend on :8000.
export default defineConfig({
  base: "./",
  build: { outDir: "dist", emptyOutDir: true, sourcemap: false, target: "es2022" },
  server: {
    proxy: {
      "/api/live": { target: "ws://127.0.0.1:8000", ws: true },
      "/api": "http://127.0.0.1:8000",
    },
  },
});
