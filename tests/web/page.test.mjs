// The live page in a real browser (the system's headless Chromium, driven
// by playwright-core), used as a person would: `mimu live --simulate 10
// --web 127.0.0.1:0` runs, the page opens, T-pose is pressed too early
// (refused, with a message), N-pose then T-pose are pressed, the report
// appears, the skeleton's joints move with the simulated person (read
// from the page's own state), the drawing area is not blank (and a
// screenshot is saved), and Record then Stop leave a file that the crate
// reads back.
//
//   node tests/web/page.test.mjs target/release/mimu [screenshot.png]
//   MIMU_PROTOCOL=slimevr node tests/web/page.test.mjs ...   (ten simulated SlimeVR trackers)
//   MIMU_PROTOCOL=slimevr MIMU_HEADING=joints node ...          (6-axis, drifting, corrected through the joints:
//                                                                the functional flow, N-pose then the motion's bars)

import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, existsSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium } from "playwright-core";

const mimu = process.argv[2] ?? "target/release/mimu";
const shot = process.argv[3] ?? join(tmpdir(), "mimu-live-page.png");
const browserPath = process.env.CHROMIUM ?? "/usr/bin/chromium";
const dir = mkdtempSync(join(tmpdir(), "mimu-web-"));
const recordPath = join(dir, "session.csv");

function fail(message) {
  console.error("FAIL: " + message);
  process.exitCode = 1;
  throw new Error(message);
}
function check(ok, message) {
  if (!ok) fail(message);
  console.log("ok: " + message);
}

// the program, and the page's address from its first lines
const protocol = process.env.MIMU_PROTOCOL ? ["--protocol", process.env.MIMU_PROTOCOL] : [];
if (process.env.MIMU_HEADING) protocol.push("--heading", process.env.MIMU_HEADING);
const live = spawn(mimu, ["live", ...protocol, "--simulate", "10", "--web", "127.0.0.1:0", "--record", recordPath], {
  stdio: ["ignore", "pipe", "pipe"],
});
let out = "";
live.stdout.on("data", (d) => { out += d; });
live.stderr.on("data", (d) => { out += d; });
const exited = new Promise((resolve) => live.on("exit", (code, signal) => resolve({ code, signal })));
const url = await new Promise((resolve, reject) => {
  const timer = setTimeout(() => reject(new Error("no web address within 20 s:\n" + out)), 20000);
  const look = () => {
    const m = out.match(/web page: (http:\/\/[0-9.:]+\/)/);
    if (m) { clearTimeout(timer); resolve(m[1]); } else setTimeout(look, 50);
  };
  look();
});
console.log("page at " + url);

const browser = await chromium.launch({
  executablePath: browserPath,
  headless: true,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  page.on("pageerror", (e) => fail("the page threw: " + e.message));
  const consoleErrors = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  await page.goto(url);
  // before the calibration the view shows a default pose, not an empty grid
  await page.waitForTimeout(500);
  const before = await page.evaluate(() => {
    const c = document.getElementById("view");
    const copy = document.createElement("canvas");
    copy.width = c.width; copy.height = c.height;
    const g = copy.getContext("2d");
    g.drawImage(c, 0, 0);
    const px = g.getImageData(0, 0, copy.width, copy.height).data;
    let grey = 0;
    for (let i = 0; i < px.length; i += 4) if (px[i] > 120 && px[i + 1] > 130 && px[i + 2] > 140) grey++;
    return grey;
  });
  check(before > 50, `before the calibration a default pose is drawn (${before} light pixels)`);
  // names from outside are text, never markup
  const injected = await page.evaluate(() => {
    const s = JSON.parse(JSON.stringify(window.mimu.state));
    s.boards[0].name = '<img id="x" src="x" onerror="window.pwned=1">';
    s.messages = ['<b id="y">bold</b>'];
    show(s);
    return { img: !!document.getElementById("x"), b: !!document.getElementById("y"),
             text: document.getElementById("boards").rows[0].cells[0].textContent };
  });
  check(!injected.img && !injected.b && /<img/.test(injected.text), "names are shown as text, not inserted as HTML");
  check(/\(deg\)/.test(await page.textContent("#legend")), "the plot has a legend with units");
  const state = () => page.evaluate(() => window.mimu.state);
  const until = async (what, test, seconds) => {
    const end = Date.now() + seconds * 1000;
    for (;;) {
      const s = await state();
      if (s && test(s)) return s;
      if (Date.now() > end) fail(`${what} within ${seconds} s (last stage: ${s && s.stage}, messages: ${s && s.messages.join(" | ")})`);
      await page.waitForTimeout(100);
    }
  };
  const errorText = () => page.textContent("#error");

  const ready = await until("every board live", (s) => s.all_live && s.next === "npose", 30);
  check(true, "the page shows every board live");
  const functional = ready.method === "functional";
  check(/method: /.test(await page.textContent("#method")), `the page says the method (${ready.method})`);

  if (functional) {
    // 6-axis trackers: no T-pose in this flow, and no button for it
    const shown = await page.evaluate(() => getComputedStyle(document.getElementById("tpose")).display);
    check(shown === "none", "the functional flow shows no T-pose button");
    const steps = await page.evaluate(() => [...document.querySelectorAll("#steps li")].map((l) => l.dataset.step));
    check(steps.join(",") === "npose,motion", `the steps in order: ${steps.join(", ")}`);
  } else {
    // a wrong press gets a message, not a silent no-op
    await page.click("#tpose");
    await page.waitForFunction(() => document.getElementById("error").textContent.length > 0, null, { timeout: 5000 });
    check(/N-pose first/.test(await errorText()), `T-pose before the N-pose is refused: "${await errorText()}"`);
  }

  // N-pose, then T-pose. A board that drops for longer than the session's
  // grace (a clock bound widened on a loaded machine) sends the session
  // back to waiting, as a person would see: then they press N-pose again
  // (at most three attempts, each one reported).
  let done = null;
  for (let attempt = 1; attempt <= 3 && !done; attempt++) {
    await until("every board live, N-pose next", (s) => s.all_live && s.next === "npose", 30);
    await page.click("#npose");
    await page.waitForTimeout(300);
    if ((await errorText()) !== "") { console.log(`note: attempt ${attempt}: N-pose refused: ${await errorText()}`); continue; }
    await until("the N-pose recorded", (s) => s.next === "tpose" || s.next === "npose" || s.stage === "motion", 20);
    if (functional) {
      // the motion follows by itself: the bars fill, one per hinge
      const moving = await until("the motion", (s) => s.stage === "motion" && Object.keys(s.hinges).length === 4, 10);
      check(true, `the motion step follows the N-pose by itself (${Object.keys(moving.hinges).join(", ")})`);
      await page.waitForFunction(() => document.querySelectorAll("#hinges .hinge").length === 4, null, { timeout: 5000 });
      const bars = await page.evaluate(() => [...document.querySelectorAll("#hinges .hinge")].map((h) => [h.dataset.hinge, h.querySelector(".fill").style.width]));
      check(bars.every(([, w]) => /^\d+(\.\d+)?%$/.test(w)), `the page shows a bar per hinge (${bars.map((b) => b.join(" ")).join(", ")})`);
      const now = await page.evaluate(() => document.querySelector("#steps li.now")?.dataset.step);
      check(now === "motion", "the steps show the motion as the one now");
      // a moment into the walk, the bars part-way (for the screenshot)
      await until("the bars moving", (s) => s.stage !== "motion" || Object.values(s.hinges).some((p) => p >= 30), 5);
      check(await page.textContent("#countdown") === "", "no countdown left over from the N-pose");
      await page.screenshot({ path: shot.replace(/\.png$/, "-motion.png") });
      check(existsSync(shot.replace(/\.png$/, "-motion.png")), "a screenshot of the motion step saved");
    } else {
      if ((await state()).next !== "tpose") { console.log(`note: attempt ${attempt}: the N-pose started again (a board dropped)`); continue; }
      await page.click("#tpose");
    }
    const end = await until("the quality report, or the session back to waiting",
      (s) => (s.stage === "calibrated" && s.report) || (s.stage === "waiting" && s.next === "npose"), 30);
    if (end.stage === "calibrated") done = end;
    else console.log(`note: attempt ${attempt} went back to waiting: ` + end.messages.slice(-3).join(" | "));
  }
  check(done !== null, functional ? "N-pose, then the motion, calibrate (within three attempts)" : "N-pose, then T-pose, calibrate (within three attempts)");
  if (functional) {
    // the heading through the joints settles, and the page says so
    const said = await page.textContent("#headingstate");
    check(/heading through the joints: (settling|on)/.test(said), `the page says the heading's state ("${said}")`);
    check(done.boards.slice(1).some((b) => b.heading_rating === "settling") || /settling/.test(said),
      "right after the calibration the estimates are settling");
  }
  check(/calibration report/.test(done.report), "the report appears");
  check(/calibration report/.test(await page.textContent("#report")), "the report is on the page");
  const prompt = await page.textContent("#prompt");
  const highlighted = await page.evaluate(() => document.getElementById("npose").className);
  check(/calibrated/.test(prompt) && highlighted !== "next",
    `after a good calibration the page does not ask for another ("${prompt}")`);
  const wraps = await page.evaluate(() => {
    const r = document.getElementById("report");
    return getComputedStyle(r).whiteSpace;
  });
  check(wraps === "pre", "the report's table does not wrap");

  // the skeleton moves with the person: its joints, from the page's state
  const a = (await state()).skeleton.joints_m;
  await page.waitForTimeout(800);
  const b = (await state()).skeleton.joints_m;
  let moved = 0;
  for (let i = 0; i < a.length; i++) moved = Math.max(moved, Math.hypot(a[i][0] - b[i][0], a[i][1] - b[i][1], a[i][2] - b[i][2]));
  check(a.length === 10 && moved > 0.005, `the skeleton's joints move (${(moved * 1000).toFixed(1)} mm in 0.8 s)`);
  check(/knee flexion/.test(await page.textContent("#angles")), "the joint angles are shown");
  if (process.env.MIMU_HEADING === "joints") {
    // the report says the trackers' headings are their own, and what is on
    check(/heading not shared/.test(done.report) && /--heading joints is on/.test(done.report),
      "the report says the 6-axis trackers' headings are their own and that --heading joints is on");
    // the boards' heading column: the reference, then estimates once the joints move
    const cells = () => page.evaluate(() => [...document.getElementById("boards").rows].map((r) => r.cells[4].textContent));
    const end = Date.now() + 60000; // settling, then tracking (about 30 s)
    let shown = await cells();
    let settling = shown.some((t) => /settling/.test(t));
    while (Date.now() < end && shown.filter((t) => /tracking/.test(t)).length < 9) {
      await page.waitForTimeout(200);
      shown = await cells();
      settling ||= shown.some((t) => /settling/.test(t));
    }
    check(settling, "the boards' heading column says settling before tracking");
    check(shown[0] === "reference" && shown.slice(1).every((t) => /^-?\d+\.\d\u00b0 \u00b1\d+\.\d tracking$/.test(t)),
      `each board's heading through the joints is on the page (${shown[0]}; ${shown[9]})`);
  }

  // the drawing area is not blank: its pixels, read in the page
  await page.waitForTimeout(300);
  const drawn = await page.evaluate(() => {
    const c = document.getElementById("view");
    const copy = document.createElement("canvas");
    copy.width = c.width; copy.height = c.height;
    const g = copy.getContext("2d");
    g.drawImage(c, 0, 0);
    const px = g.getImageData(0, 0, copy.width, copy.height).data;
    const bg = [px[0], px[1], px[2]];
    let other = 0, bright = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 30) other++;
      if (px[i] + px[i + 1] + px[i + 2] > 450) bright++;
    }
    return { other, bright, renderer: window.mimu.renderer, frames: window.mimu.drawn };
  });
  check(drawn.other > 500 && drawn.bright > 20,
    `the 3D view is drawn (${drawn.renderer}: ${drawn.other} pixels off the background, ${drawn.bright} bright, ${drawn.frames} frames)`);
  await page.screenshot({ path: shot });
  check(existsSync(shot) && statSync(shot).size > 10000, "screenshot saved to " + shot);

  // recording: Record, then Stop; the file reads back with the crate
  await page.click("#record");
  await until("recording", (s) => s.recording.active, 5);
  await page.waitForTimeout(1500);
  await page.click("#stop");
  const rec = await until("the recording stopped", (s) => !s.recording.active && s.recording.file, 5);
  check(rec.recording.duration_s > 1.0, `recorded ${rec.recording.duration_s.toFixed(2)} s to ${rec.recording.file}`);
  await page.click("#stop");
  await page.waitForFunction(() => /not recording/.test(document.getElementById("error").textContent), null, { timeout: 5000 });
  check(true, "Stop while not recording is refused with a message");
  check(existsSync(recordPath), "the recording is on disk");
  const back = execFileSync(mimu, ["convert", recordPath, join(dir, "back.sto")]).toString();
  const frames = Number((back.match(/(\d+) frames/) || [])[1]);
  check(/10 sensors/.test(back) && frames > 100, "the recording reads back: " + back.trim());
  // the program stops: the boards' states age out, none stays "live"
  live.kill("SIGINT");
  await exited;
  await page.waitForFunction(() => window.mimu.disconnected === true, null, { timeout: 10000 });
  const states = await page.evaluate(() => [...document.getElementById("boards").rows].map((r) => r.cells[1].textContent));
  check(states.length === 10 && states.every((t) => !/live/.test(t)), `after the program stops no board shows live (${states[0]})`);
  // refused presses answer 409 (with their reason, shown): Chromium logs
  // those, and the lost connection; nothing else, no 404 (the favicon was)
  const real = consoleErrors.filter((t) => !/\b409\b|ERR_CONNECTION_REFUSED|EventSource|net::/.test(t));
  check(real.length === 0, `no other console errors (${real.join(" | ") || "none"})`);
} finally {
  await browser.close();
  live.kill("SIGINT");
}
const { code, signal } = await exited;
check(code === 0, `mimu live stops cleanly on Ctrl-C (exit ${code}${signal ? ", " + signal : ""})`);
