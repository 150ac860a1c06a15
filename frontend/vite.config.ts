import { resolve } from "node:path";
import { defineConfig } from "vite";

// Two pages: the experimenter dashboard (served at /) and the participant questionnaire
// (served at /questionnaire/{token}). FastAPI serves dist/; `npm run dev` proxies the API.
const api = process.env.DEMOSHAPE_API ?? "http://127.0.0.1:8000";

export default defineConfig({
  build: {
    outDir: "dist",
    emptyOutDir: true,
    rollupOptions: {
      input: {
        index: resolve(import.meta.dirname, "index.html"),
        questionnaire: resolve(import.meta.dirname, "questionnaire.html"),
      },
    },
  },
  server: { proxy: { "/api": api, "/docs": api, "/openapi.json": api } },
});
