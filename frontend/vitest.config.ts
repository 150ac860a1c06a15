import { defineConfig } from "vitest/config";

// The unit tests of the pages' logic (tests/*.test.ts), in Node with the browser's globals
// replaced by the fakes of tests/fakes.ts; the pages themselves are tested in tests/e2e.
export default defineConfig({
  test: {
    include: ["tests/**/*.test.ts"],
    environment: "node",
    restoreMocks: true,
    unstubGlobals: true,
  },
});
