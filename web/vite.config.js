// Relative asset paths so the binary can serve dist/ from any prefix; one small bundle.
export default {
  base: "./",
  build: { outDir: "dist", emptyOutDir: true, chunkSizeWarningLimit: 1024 },
};
