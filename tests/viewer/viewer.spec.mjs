// End-to-end test of the /viewer page in headless Debian chromium.
//
//   BASE_URL=http://127.0.0.1:PORT node tests/viewer/viewer.spec.mjs   (a running service)
//   RRTFORMER_BIN=target/release/rrtformer node tests/viewer/viewer.spec.mjs   (started here)
//
// Checks: no request leaves loopback; a click-click plan on grid_2d draws the
// response's path (and tree); the map is stored once (PUT /v1/maps) and
// planned on by id, uploaded again after MAP_NOT_FOUND and after a drawn edit,
// and sent inline when the PUT is refused; a start inside an obstacle shows
// its code and detail; the first plan on nav2_warehouse (timed, printed); in
// session mode a stroke across the path is pushed as map patches, re-planned,
// and the new path replaces the old one; a second page opening the session by
// id draws the session's map (the stroke in it); the TurtleBot scenario
// re-plans around its moving box while the robot drives. Screenshots go to
// SHOTS (default docs/viewer). VIEWER_ASSETS=src/http/viewer serves app.js
// and app.css from that folder instead of the binary (edit without a build).
import { chromium } from "playwright-core";
import { spawn } from "node:child_process";
import { mkdirSync, readFileSync, statSync } from "node:fs";
import { dirname, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import assert from "node:assert/strict";

const here = dirname(fileURLToPath(import.meta.url));
const SHOTS = resolve(process.env.SHOTS || resolve(here, "../../docs/viewer"));
const REQUIRE_TREE = process.env.REQUIRE_TREE !== "0";
let service = null;

async function startService() {
  if (process.env.BASE_URL) return process.env.BASE_URL.replace(/\/$/, "");
  const bin = process.env.RRTFORMER_BIN || resolve(here, "../../target/release/rrtformer");
  service = spawn(bin, ["serve", "--addr", "127.0.0.1:0"], { stdio: ["ignore", "pipe", "inherit"] });
  return await new Promise((ok, fail) => {
    let out = "";
    const t = setTimeout(() => fail(new Error("service did not start: " + out)), 30000);
    service.stdout.on("data", (d) => {
      out += d;
      const m = /rrtformer listening on (http:\/\/\S+)/.exec(out);
      if (m) { clearTimeout(t); ok(m[1]); }
    });
    service.on("exit", (c) => fail(new Error("service exited " + c + ": " + out)));
  });
}

const step = (s) => console.log("-- " + s);
const close = (a, b, eps = 1e-9) => Math.abs(a - b) <= eps;

async function main() {
  const base = await startService();
  const origin = new URL(base).origin;
  mkdirSync(SHOTS, { recursive: true });
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run", "--disable-background-networking", "--disable-component-update"],
  });
  const outside = [], pageErrors = [];
  const loopback = (u) => /^(https?|wss?):\/\/127\.0\.0\.1(:\d+)?\//.test(u) || u.startsWith("data:") || u.startsWith("blob:");
  try {
    const context = await browser.newContext({ viewport: { width: 1400, height: 860 } });
    const ASSETS = process.env.VIEWER_ASSETS;
    const TYPES = { "app.js": "text/javascript", "app.css": "text/css" };
    await context.route("**/*", (route) => {
      const u = route.request().url();
      const asset = ASSETS && /\/viewer\/(app\.(js|css))$/.exec(new URL(u).pathname);
      if (asset) return route.fulfill({ status: 200, contentType: TYPES[asset[1]], body: readFileSync(resolve(ASSETS, asset[1])) });
      if (loopback(u)) return route.continue();
      outside.push(u);
      return route.abort();
    });
    const page = await context.newPage();
    page.on("request", (r) => { if (!loopback(r.url())) outside.push(r.url()); });
    page.on("websocket", (ws) => { if (!loopback(ws.url())) outside.push(ws.url()); });
    page.on("pageerror", (e) => pageErrors.push(String(e)));
    const puts = [];
    page.on("request", (r) => { if (r.method() === "PUT" && r.url().includes("/v1/maps/")) puts.push(r.url()); });
    const planBody = (resp) => resp.request().postDataJSON();
    page.on("console", (m) => { if (m.type() === "error" && !/Failed to load resource/.test(m.text())) pageErrors.push("console: " + m.text()); });

    step("the page loads");
    await page.goto(base + "/viewer", { waitUntil: "load" });
    await page.waitForFunction(() => window.__viewer && window.__viewer.ready, null, { timeout: 15000 });
    const names = await page.$$eval("#example option", (os) => os.map((o) => o.value).filter(Boolean));
    for (const n of ["grid_2d", "nav2_warehouse"]) assert.ok(names.includes(n), `example ${n} listed: ${names}`);
    const planners = await page.$$eval("#planner option", (os) => os.map((o) => o.value));
    assert.ok(planners.includes("rrt_star"), "planners listed: " + planners);

    // Waits for this load to finish: the map info alone may still name
    // the same example from before (then clicks raced the load's reset).
    const loadExample = async (name) => {
      const before = await page.evaluate(() => window.__viewer.loads);
      await page.selectOption("#example", name);
      await page.waitForFunction(([n, b]) => window.__viewer.loads > b
        && document.getElementById("mapInfo").textContent.startsWith(n + ":"), [name, before], { timeout: 30000 });
    };
    const clickWorld = async (x, y) => {
      const [cx, cy] = await page.evaluate(([x, y]) => window.__viewer.worldToClient(x, y), [x, y]);
      await page.mouse.click(cx, cy);
    };
    const pixel = (x, y) => page.evaluate(([x, y]) => {
      const c = document.getElementById("canvas"), p = window.__viewer.worldToClient(x, y), r = c.getBoundingClientRect();
      const dpr = c.width / r.width;
      const d = c.getContext("2d").getImageData(Math.round((p[0] - r.left) * dpr) - 1, Math.round((p[1] - r.top) * dpr) - 1, 3, 3).data;
      let best = [0, 0, 0, 0];
      for (let i = 0; i < 9; i++) if (d[4 * i] - d[4 * i + 1] > best[0] - best[1]) best = Array.from(d.slice(4 * i, 4 * i + 4));
      return best; // the reddest of the 3 x 3 pixels around the point
    }, [x, y]);
    const isRed = (px) => px[0] > 180 && px[0] - px[1] > 100 && px[0] - px[2] > 100;

    step("plan mode: click a start and a goal on grid_2d, then Plan");
    await loadExample("grid_2d");
    await clickWorld(2.5, 2.5);
    await clickWorld(17.5, 2.5);
    const pts = await page.evaluate(() => [window.__viewer.start, window.__viewer.goal]);
    assert.ok(close(pts[0][0], 2.5, 0.1) && close(pts[0][1], 2.5, 0.1), "start set by the click: " + pts[0]);
    assert.ok(close(pts[1][0], 17.5, 0.1) && close(pts[1][1], 2.5, 0.1), "goal set by the click: " + pts[1]);
    const isPlan = (r) => r.url().endsWith("/v1/plan") && r.request().method() === "POST";
    const planResponses = [];
    page.on("response", (r) => { if (isPlan(r)) planResponses.push(r); });
    const respP = page.waitForResponse(isPlan);
    await page.click("#planBtn");
    const planResp = await respP;
    const resp = await planResp.json();
    const sentMap = planBody(planResp).map;
    assert.ok(/^viewer-[0-9a-f]{32}$/.test(sentMap.id) && /^[0-9a-f]{64}$/.test(sentMap.digest), "planned by stored id and digest: " + JSON.stringify(sentMap));
    assert.ok(puts.length <= 1, "the map was stored at most once: " + puts);
    assert.equal((await page.evaluate(() => window.__viewer.mapTransfer)).mode, "stored");
    await page.waitForFunction(() => window.__viewer.planCount === 1);
    const v = await page.evaluate(() => ({ path: window.__viewer.drawnPath, last: window.__viewer.lastResponse, tree: window.__viewer.drawnTree }));
    assert.equal(resp.status, "solved");
    assert.deepEqual(v.last.path, resp.path, "the page kept the response's path");
    assert.deepEqual(v.path, resp.path, "the drawn path is the response's path");
    assert.ok(close(resp.path[0][0], pts[0][0]) && close(resp.path[0][1], pts[0][1]), "the path starts at the clicked start");
    assert.ok(close(resp.path.at(-1)[0], pts[1][0]) && close(resp.path.at(-1)[1], pts[1][1]), "the path ends at the clicked goal");
    if (REQUIRE_TREE) {
      assert.ok(Array.isArray(resp.tree) && resp.tree.length > 0, "include_tree gave a tree");
      assert.equal(v.tree.length, resp.tree.length, "the whole tree is drawn");
    }
    const mid = [(resp.path[1][0] + resp.path[2][0]) / 2, (resp.path[1][1] + resp.path[2][1]) / 2];
    { const px = await pixel(...mid); assert.ok(isRed(px), "the path is drawn on the canvas at " + mid + ": " + px); }
    const statsText = await page.textContent("#stats");
    assert.ok(statsText.includes("time to first solution") && statsText.includes(String(resp.stats.nodes)), "statistics shown");
    assert.ok((await page.$$("#chart path")).length === 1, "cost curve drawn");
    console.log(`grid_2d: ${resp.path.length} path points, cost ${resp.cost.toFixed(3)}, tree ${resp.tree ? resp.tree.length : "–"} edges; map stored as ${sentMap.id}`);

    step("stored map: planned on by id again, uploaded again after MAP_NOT_FOUND, after a drawn edit, inline when PUT is refused");
    const planOnce = async () => {
      const n = planResponses.length, count = await page.evaluate(() => window.__viewer.planCount);
      await page.click("#planBtn");
      await page.waitForFunction((c) => window.__viewer.planCount === c + 1 && !document.getElementById("planBtn").disabled, count);
      assert.ok(planResponses.length > n, "a plan was posted");
      const r = planResponses.at(-1); // after a retry, the last one
      return { r, body: planBody(r), how: await page.evaluate(() => window.__viewer.mapTransfer), posts: planResponses.length - n };
    };
    const putsBefore = puts.length;
    let again = await planOnce();
    assert.deepEqual(again.body.map, sentMap, "the same map goes by the same id");
    assert.equal(puts.length, putsBefore, "not uploaded again");
    assert.equal(again.how.bytes, 0);
    assert.ok(JSON.stringify(again.body).length < 1000, "the plan body is small");
    // The map goes away (evicted, restarted): the page uploads it again and retries once.
    const deleted = await page.evaluate((id) => fetch("/v1/maps/" + id, { method: "DELETE" }).then((r) => r.status), sentMap.id);
    assert.equal(deleted, 204);
    again = await planOnce();
    assert.equal(again.r.status(), 200, "the retry answered");
    assert.equal(again.how.retried, "MAP_NOT_FOUND");
    assert.equal(again.posts, 2, "one refused plan, one retry");
    assert.equal(puts.length, putsBefore + 1, "uploaded once more");
    // A drawn edit makes another map: another id, uploaded.
    const stroke = async (a, b) => {
      const [fx, fy] = await page.evaluate(([x, y]) => window.__viewer.worldToClient(x, y), a);
      const [tx, ty] = await page.evaluate(([x, y]) => window.__viewer.worldToClient(x, y), b);
      await page.mouse.move(fx, fy); await page.mouse.down();
      for (let i = 1; i <= 5; i++) await page.mouse.move(fx + ((tx - fx) * i) / 5, fy + ((ty - fy) * i) / 5);
      await page.mouse.up();
      await page.waitForTimeout(150);
    };
    await page.check("input[name=tool][value=draw]");
    await stroke([1.5, 13.5], [3.5, 13.5]);
    again = await planOnce();
    assert.notEqual(again.body.map.id, sentMap.id, "an edited map is another map");
    assert.equal(again.how.mode, "stored");
    assert.equal(puts.length, putsBefore + 2);
    // A refused PUT (here a 413 made up by the test): the map goes inline.
    await page.route("**/v1/maps/**", (route) => route.request().method() === "PUT"
      ? route.fulfill({ status: 413, contentType: "application/problem+json", body: JSON.stringify({ type: "about:blank", title: "Payload Too Large", status: 413, code: "PAYLOAD_TOO_LARGE", detail: "refused by the test" }) })
      : route.fallback());
    await stroke([1.5, 12.5], [3.5, 12.5]);
    again = await planOnce();
    await page.unroute("**/v1/maps/**");
    assert.equal(again.r.status(), 200);
    assert.equal(again.how.mode, "inline");
    assert.equal(again.body.map.format, "grid", "the edited map inline");
    assert.ok(/PAYLOAD_TOO_LARGE/.test(again.how.refusal));
    assert.ok((await page.textContent("#stats")).includes("inline"), "the statistics say how the map went");
    await page.check("input[name=tool][value=point]");
    await loadExample("grid_2d"); // the unedited map again
    await clickWorld(2.5, 2.5);
    await clickWorld(17.5, 2.5);

    step("an error from the service is shown with its code and detail");
    await clickWorld(10.5, 5.5); // column 10 is a wall
    await clickWorld(17.5, 2.5);
    const errP = page.waitForResponse(isPlan);
    await page.click("#planBtn");
    const problem = await (await errP).json();
    assert.equal(problem.code, "START_OCCUPIED");
    await page.waitForSelector("#error:not([hidden])");
    const errText = await page.textContent("#error");
    assert.ok(errText.includes(problem.code) && errText.includes(problem.detail), `error box shows code and detail: ${errText}`);
    console.log("error shown: " + errText.replace(/\n/g, " | "));

    step("first plan on nav2_warehouse (the largest nav2 map)");
    const t0 = Date.now();
    await loadExample("nav2_warehouse");
    const tLoaded = Date.now();
    await page.click("#planBtn");
    await page.waitForFunction(() => window.__viewer.planCount === 6 || window.__viewer.errors.length > 1, null, { timeout: 60000 });
    const whErr = await page.evaluate(() => window.__viewer.errors.slice(1));
    assert.deepEqual(whErr, [], "the warehouse plan was refused");
    const t1 = Date.now();
    const wh = await page.evaluate(() => ({ t: window.__viewer.timings, r: window.__viewer.lastResponse, m: window.__viewer.map, how: window.__viewer.mapTransfer }));
    assert.equal(wh.r.status, "solved", "warehouse plan solved: " + wh.r.status);
    assert.equal(wh.how.mode, "stored", "the warehouse is planned on by id");
    console.log(`nav2_warehouse (${wh.m.w} x ${wh.m.h} cells): first plan shown ${t1 - t0} ms after choosing the example ` +
      `(fetch + decode + draw the map ${tLoaded - t0} ms, of which decode ${wh.t.load_ms.toFixed(0)} ms; Plan → path drawn ${t1 - tLoaded} ms: ` +
      `store the map ${(wh.t.map_bytes / 1e6).toFixed(2)} MB + plan by id (${wh.t.body_bytes} B body) ${wh.t.request_ms.toFixed(0)} ms with planning_time_ms ${wh.r.stats.planning_time_ms.toFixed(0)}, draw ${wh.t.draw_ms.toFixed(0)} ms)`);
    // clicked from the page itself: timed by the page, not by playwright's actionability waits
    await page.evaluate(() => document.getElementById("planBtn").click());
    await page.waitForFunction(() => window.__viewer.planCount === 7, null, { timeout: 60000 });
    const wh2 = await page.evaluate(() => ({ t: window.__viewer.timings, r: window.__viewer.lastResponse, how: window.__viewer.mapTransfer }));
    assert.equal(wh2.how.bytes, 0, "the second warehouse plan sends no map");
    console.log(`nav2_warehouse, second plan (map already stored): Plan → path drawn ${(wh2.t.request_ms + wh2.t.draw_ms).toFixed(0)} ms: request ${wh2.t.request_ms.toFixed(0)} ms ` +
      `with planning_time_ms ${wh2.r.stats.planning_time_ms.toFixed(0)} and a ${wh2.t.body_bytes} B body, draw ${wh2.t.draw_ms.toFixed(0)} ms`);

    step("the screenshot: nav2_tb3_sandbox with its tree");
    await loadExample("nav2_tb3_sandbox");
    await page.fill("#p_max_iterations", "500"); // a tree small enough for a < 300 KB screenshot
    await page.fill("#p_max_time_ms", "1000");
    await page.click("#planBtn");
    await page.waitForFunction(() => window.__viewer.planCount === 8, null, { timeout: 30000 });
    await page.waitForTimeout(300); // the whole tree drawn
    assert.equal(await page.evaluate(() => window.__viewer.lastResponse.status), "solved");
    await page.screenshot({ path: SHOTS + "/plan.png" });

    // A 4-unit stroke across `path`, perpendicular to it, at `frac` of its
    // length: its middle in world units and its ends in page pixels.
    const strokeAcross = async (path, frac) => {
      const lens = [0];
      for (let i = 1; i < path.length; i++) lens.push(lens[i - 1] + Math.hypot(path[i][0] - path[i - 1][0], path[i][1] - path[i - 1][1]));
      const target = lens.at(-1) * frac;
      let k = 1;
      while (k < path.length - 1 && lens[k] < target) k++;
      const f = (target - lens[k - 1]) / (lens[k] - lens[k - 1] || 1);
      const a = path[k - 1], b = path[k], c = [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f];
      const dl = Math.hypot(b[0] - a[0], b[1] - a[1]), n = [-(b[1] - a[1]) / dl, (b[0] - a[0]) / dl];
      const at = ([x, y]) => page.evaluate(([x, y]) => window.__viewer.worldToClient(x, y), [x, y]);
      return { c, from: await at([c[0] - 2 * n[0], c[1] - 2 * n[1]]), to: await at([c[0] + 2 * n[0], c[1] + 2 * n[1]]) };
    };

    step("session mode: a stroke across the path re-plans it");
    await page.check("input[name=mode][value=session]");
    await loadExample("grid_2d");
    await page.click("#createSession");
    await page.waitForFunction(() => { const s = window.__viewer.session; return s && s.open && s.pushed >= 1; }, null, { timeout: 15000 });
    const old = await page.evaluate(() => window.__viewer.drawnPath);
    assert.ok(old.length >= 2, "the session's first plan is drawn");
    // a short stroke across the path, perpendicular to it, a quarter along
    const { c, from, to } = await strokeAcross(old, 0.25);
    const before = await page.evaluate(() => window.__viewer.session.pushed);
    const tDrag = Date.now();
    await page.mouse.move(from[0], from[1]);
    await page.mouse.down();
    for (let i = 1; i <= 10; i++) await page.mouse.move(from[0] + ((to[0] - from[0]) * i) / 10, from[1] + ((to[1] - from[1]) * i) / 10);
    await page.mouse.up();
    await page.waitForFunction((b) => { const s = window.__viewer.session; return s.plans.some((p, i) => i >= 1 && p.reason === "blocked"); }, before, { timeout: 15000 });
    await page.waitForTimeout(300); // let improvements arrive and be drawn
    const ses = await page.evaluate(() => ({ s: window.__viewer.session, path: window.__viewer.drawnPath }));
    const lastPlan = ses.s.plans.at(-1);
    assert.deepEqual(ses.path, lastPlan.path, "the page draws the latest pushed plan");
    assert.notDeepEqual(ses.path, old, "the old path is gone");
    assert.ok(!isRed(await pixel(...c)), "no path is drawn where the stroke crossed the old one");
    const blocked = ses.s.plans.find((p) => p.reason === "blocked");
    console.log(`session: ${ses.s.pushed} plans pushed (${ses.s.plans.map((p) => p.reason ?? "initial").join(", ")}); ` +
      `re-plan latency (stroke sent → blocked plan drawn) ${blocked.latency_ms != null ? blocked.latency_ms.toFixed(1) + " ms" : "n/a"}, ` +
      `drag to re-plan ${Date.now() - tDrag} ms incl. improvements`);
    const sesText = await page.textContent("#sessionStats");
    assert.ok(/re-plan latency/.test(sesText), "latency shown");

    step("a second page opens the session by id and draws the session's map");
    {
      const other = await context.newPage();
      other.on("pageerror", (e) => pageErrors.push("second page: " + String(e)));
      await other.goto(base + "/viewer", { waitUntil: "load" });
      await other.waitForFunction(() => window.__viewer && window.__viewer.ready, null, { timeout: 15000 });
      await other.check("input[name=mode][value=session]");
      const sid = await page.evaluate(() => window.__viewer.session.id);
      const getP = other.waitForResponse((r) => r.url().includes("/v1/sessions/" + sid + "?include=map"));
      await other.fill("#sessionId", sid);
      await other.click("#openSession");
      const got = await (await getP).json();
      await other.waitForFunction(() => { const s = window.__viewer.session; return s && s.open && s.pushed >= 1; }, null, { timeout: 15000 });
      const seen = await other.evaluate(([x, y]) => ({ map: window.__viewer.map, cell: window.__viewer.cellAt(x, y), free: window.__viewer.cellAt(1.5, 1.5), path: window.__viewer.drawnPath }), c);
      assert.equal(got.map.format, "grid");
      assert.deepEqual([seen.map.w, seen.map.h], got.map.size, "the session's map is drawn");
      assert.equal(seen.cell, "obstacle", "the stroke made in the first page is in the map drawn");
      assert.equal(seen.free, "free");
      assert.deepEqual(seen.path, ses.path, "and the session's latest plan");
      assert.ok((await other.textContent("#mapInfo")).startsWith("session "), "the map info says whose map it is");

      // A stroke from the first page across the new path, 60 % along it: the
      // second page learns of it from the re-plan pushed on a map version it
      // did not cause, and draws the session's map again.
      const { c: c2, from: f2, to: e2 } = await strokeAcross(ses.path, 0.6);
      assert.equal(await other.evaluate(([x, y]) => window.__viewer.cellAt(x, y), c2), "free", "not blocked before the second stroke");
      await page.mouse.move(f2[0], f2[1]);
      await page.mouse.down();
      for (let i = 1; i <= 10; i++) await page.mouse.move(f2[0] + ((e2[0] - f2[0]) * i) / 10, f2[1] + ((e2[1] - f2[1]) * i) / 10);
      await page.mouse.up();
      await other.waitForFunction(([x, y]) => window.__viewer.cellAt(x, y) === "obstacle", c2, { timeout: 15000 });
      console.log("second page: the first page's stroke drawn after its re-plan arrived (map fetched again)");
      await other.close();
    }

    step("session mode: the moving box");
    await page.click("#movingBox");
    await page.waitForTimeout(1600);
    await page.screenshot({ path: SHOTS + "/session.png" });
    await page.click("#movingBox"); // stop
    const after = await page.evaluate(() => ({ s: window.__viewer.session, e: window.__viewer.errors }));
    assert.ok(after.s.pushed > ses.s.pushed, "the moving box made the session re-plan");
    assert.equal(after.e.length, 1, "no errors besides the START_OCCUPIED one: " + JSON.stringify(after.e));
    console.log(`moving box: ${after.s.pushed - ses.s.pushed} more plans, latencies (ms) ${after.s.latencies.map((l) => l.toFixed(1)).join(" ")}`);
    await page.click("#closeSession");

    step("session mode: the TurtleBot scenario (rrtformer sim --scenario turtlebot) from the page");
    await page.selectOption("#simScale", "4");
    const tTb = Date.now();
    await page.click("#turtlebot");
    await page.waitForFunction(() => { const s = window.__viewer.scenario; return s && s.running && s.tick > 0; }, null, { timeout: 30000 });
    // until a re-plan arrives and the robot has driven a while (or reached the goal)
    await page.waitForFunction(() => {
      const s = window.__viewer.scenario;
      const replans = Object.entries(s.reasons).filter(([r]) => r !== "improved").reduce((a, [, n]) => a + n, 0);
      return s.reached || !s.running || (replans >= 1 && s.travelled > 1.0);
    }, null, { timeout: 60000, polling: 100 });
    await page.screenshot({ path: SHOTS + "/turtlebot.png" });
    const tb = await page.evaluate(() => window.__viewer.scenario);
    const tbErr = await page.evaluate(() => window.__viewer.errors.slice(1));
    assert.deepEqual(tbErr, [], "the scenario ran without errors");
    const tbReplans = Object.entries(tb.reasons).filter(([r]) => r !== "improved").reduce((a, [, n]) => a + n, 0);
    assert.ok(tbReplans >= 1, "at least one re-plan arrived: " + JSON.stringify(tb.reasons));
    assert.ok(Math.hypot(tb.robot[0] - tb.start[0], tb.robot[1] - tb.start[1]) > 0.5, "the robot moved: " + tb.robot);
    assert.ok(/TurtleBot: tick/.test(await page.textContent("#sessionStats")), "scenario progress shown");
    if (tb.running) await page.click("#turtlebot"); // stop
    console.log(`turtlebot: ${tb.tick} ticks in ${Date.now() - tTb} ms at 4x, travelled ${tb.travelled.toFixed(2)} m, ` +
      `re-plans ${JSON.stringify(tb.reasons)}, stale ${tb.stale}, re-plan latencies (ms) ${tb.latencies.map((l) => l.toFixed(1)).join(" ")}${tb.reached ? ", reached the goal" : ""}`);
    await page.click("#closeSession");

    assert.deepEqual(outside, [], "no request left loopback");
    assert.deepEqual(pageErrors, [], "no page errors");
    for (const f of ["plan.png", "session.png", "turtlebot.png"]) console.log(`${f}: ${(statSync(SHOTS + "/" + f).size / 1024).toFixed(0)} KB`);
    console.log("viewer test: ok");
  } finally {
    await browser.close();
    if (service) service.kill("SIGTERM");
  }
}

main().catch((e) => { console.error(e); if (service) service.kill("SIGTERM"); process.exit(1); });
