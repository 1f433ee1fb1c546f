# Shared by scripts/check.sh and scripts/serve.sh: installs, when missing, what the
# browser side needs. Source it; each function is idempotent and quick when
# everything is already there.

# The wasm32 target and wasm-pack (wasm-pack fetches its matching
# wasm-bindgen-cli from crates.io itself, on first use).
need_wasm_tools() {
  rustup target add wasm32-unknown-unknown
  if ! command -v wasm-pack >/dev/null 2>&1; then
    echo "== installing wasm-pack (about 2 minutes, once)"
    cargo install wasm-pack --locked
  fi
}

# Debian's Chromium and ChromeDriver, for the browser tests.
need_chromium() {
  if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then
    return
  fi
  echo "== installing Debian's chromium and chromium-driver"
  local sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q chromium chromium-driver
}

# binaryen's wasm-opt, from npm: wasm-pack's own download of it cannot reach
# the web from here. Optional — the page works without it, 40 % larger.
need_wasm_opt() {
  command -v wasm-opt >/dev/null 2>&1 || npm install -g binaryen --no-audit --no-fund
}

# Builds the wasm module into web/pkg, where index.html loads it, with the
# size-minded `web` profile, then shrinks it with wasm-opt when that is installed.
build_web() {
  wasm-pack build wasm --target web --out-dir ../web/pkg --profile web
  if command -v wasm-opt >/dev/null 2>&1; then
    wasm-opt -Oz --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
      --enable-mutable-globals web/pkg/formica_wasm_bg.wasm -o web/pkg/formica_wasm_bg.wasm
  fi
}
