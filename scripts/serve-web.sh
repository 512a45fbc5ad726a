#!/usr/bin/env bash
# Serves the browser build on this machine only: scripts/serve-web.sh [DIR] [PORT]
# (default build-web/dist, port 8000; open http://127.0.0.1:PORT/). It sends the two headers that
# make a page cross-origin isolated, without which a browser gives it no SharedArrayBuffer and
# the simulation cannot have its own thread. PLAIN=1 leaves them out, as a plain static host
# would (the page then steps inside its frame callback; tests/web checks both).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-web/dist}
port=${2:-8000}
[ -f "$dir/index.html" ] || { echo "serve-web.sh: no index.html in $dir (scripts/build-web.sh builds it)" >&2; exit 2; }
exec python3 - "$dir" "$port" "${PLAIN:-}" <<'PY'
import functools, http.server, sys
folder, port, plain = sys.argv[1], int(sys.argv[2]), bool(sys.argv[3])

class Handler(http.server.SimpleHTTPRequestHandler):
    extensions_map = {**http.server.SimpleHTTPRequestHandler.extensions_map,
                      ".wasm": "application/wasm", ".js": "text/javascript"}
    def end_headers(self):
        if not plain:
            self.send_header("Cross-Origin-Opener-Policy", "same-origin")
            self.send_header("Cross-Origin-Embedder-Policy", "require-corp")
        self.send_header("Cache-Control", "no-cache")
        super().end_headers()
    def log_message(self, *args):
        pass

server = http.server.ThreadingHTTPServer(("127.0.0.1", port),
                                         functools.partial(Handler, directory=folder))
print(f"serving {folder} on http://127.0.0.1:{server.server_port}/"
      + (" (no isolation headers)" if plain else ""), flush=True)
server.serve_forever()
PY
