// Where the dashboard connects (run by `npm test` in frontend/).
import assert from "node:assert/strict";
import { test } from "node:test";
import { liveUrl, viserUrlFor } from "../../../frontend/src/urls.ts";

function page(href: string) {
  const u = new URL(href);
  return { protocol: u.protocol, host: u.host, hostname: u.hostname, href };
}

test("the live socket follows the page's origin and its TLS", () => {
  assert.equal(liveUrl(page("http://10.0.0.5:8000/")), "ws://10.0.0.5:8000/api/live");
  assert.equal(liveUrl(page("https://console.example/")), "wss://console.example/api/live");
});

test("a loopback Viser address is rewritten for a tablet on another host", () => {
  assert.equal(
    viserUrlFor("http://127.0.0.1:8080", page("http://10.0.0.5:8000/")),
    "http://10.0.0.5:8080/",
  );
  assert.equal(
    viserUrlFor("http://0.0.0.0:8080", page("http://console.example:8000/")),
    "http://console.example:8080/",
  );
});

test("a Viser address is kept when the page is local or the address is public", () => {
  assert.equal(viserUrlFor("http://127.0.0.1:8080", page("http://localhost:8000/")), "http://127.0.0.1:8080/");
  assert.equal(
    viserUrlFor("http://viewer.example:9000", page("http://10.0.0.5:8000/")),
    "http://viewer.example:9000/",
  );
});
