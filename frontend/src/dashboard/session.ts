// Run a session: the instruction, the entry, the last entries, progress, familiarisation,
// the block's histogram, the planner's belief and the questionnaire step.

import QRCode from "qrcode";
import { ApiError, api, type Demonstration, type Instruction, type Participant, type Session, type Study } from "../api";
import { h, metres, replace } from "../dom";
import { histogram } from "../histogram";
import { enqueue, flush, onQueueChange, pending } from "../queue";
import { checkDistance, type Limits } from "../validate";

interface State {
  session: Session;
  participant: Participant;
  demonstrations: Demonstration[];
  fetchedAt: number;
}

function errorText(error: unknown): string {
  if (error instanceof ApiError) {
    const fields = error.errors.map((e) => e.message).join("; ");
    return fields ? `${error.message}: ${fields}` : error.message;
  }
  return String(error);
}

function title(text: string | null): string {
  return text === null ? "" : text.charAt(0).toUpperCase() + text.slice(1);
}

function moveText(next: Instruction): string {
  const offset = Math.abs(next.base_offset_m ?? 0);
  if (next.move === "stay" || next.move === null || offset < 0.0005) return "Robot stays where it is";
  return `Move ${next.move === "forward" ? "forward" : "back"} ${offset.toFixed(2)} m`;
}

/** A value with its sign, never "-0.00". */
function signed(value: number): string {
  const text = Math.abs(value).toFixed(2);
  if (Number(text) === 0) return text;
  return `${value < 0 ? "−" : "+"}${text}`;
}

function clock(seconds: number): string {
  const s = Math.max(0, Math.floor(seconds));
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, "0")}`;
}

/** Absolute questionnaire link (the server may give a path only). */
function absolute(url: string): string {
  return new URL(url, location.origin).toString();
}

/** Target counts per interval when the protocol's target is known here. */
function targetCounts(study: Study, n: number): number[] | null {
  const t = study.protocol.target;
  if (t.kind === "counts" && t.counts) return t.counts;
  if (t.kind === "uniform") return Array.from({ length: n }, () => study.protocol.demonstrations_per_block / n);
  return null;
}

export async function renderSession(view: HTMLElement, participantId: number): Promise<() => void> {
  const participant0 = await api.participant(participantId);
  const study = await api.study(participant0.study_id);
  const feature = study.protocol.feature;
  const limits: Limits = { low: feature.low, high: feature.high, tolerance: feature.tolerance ?? 0, plausibleMax: feature.plausible_max };
  const n = Math.round((feature.high - feature.low) / feature.interval);
  const edges = Array.from({ length: n + 1 }, (_, i) => feature.low + i * feature.interval);

  // The skeleton stays; sections are re-filled, so the input keeps focus and text across updates.
  const progress = h("section", { class: "card progress", id: "progress", "aria-label": "Progress" });
  const instruction = h("section", { class: "instruction", id: "instruction", "aria-live": "polite", "aria-label": "Instruction" });
  const input = h("input", { id: "distance", name: "distance", inputmode: "decimal", autocomplete: "off", "aria-describedby": "distance-help", "aria-invalid": "false" });
  const help = h("p", { id: "distance-help", class: "help" }, "Metres from the robot's standing position. Enter records it.");
  const record = h("button", { type: "submit", class: "primary big", id: "record" }, "Record throw");
  const invalid = h("button", { type: "button", class: "big warn", id: "invalid-throw" }, "Invalid throw (not measurable)");
  const feedback = h("p", { id: "feedback", role: "status", "aria-live": "polite" });
  const form = h(
    "form",
    // Hidden until the session has loaded: an Enter before then would have nowhere to go.
    { class: "card entry", id: "entry", "aria-label": "Landing distance", hidden: true },
    h("label", { for: "distance", class: "big-label" }, "Landing distance (m)"),
    h("div", { class: "entry-row" }, input, record),
    help,
    h("div", { class: "row" }, invalid),
    feedback,
  );
  const familiarisation = h("section", { class: "card", id: "familiarisation", "aria-label": "Familiarisation", hidden: true });
  const chart = h("section", { class: "card", id: "histogram", "aria-label": "This block's landing distances" });
  const belief = h("section", { class: "card", id: "belief", "aria-label": "What the planner believes", hidden: true });
  const entries = h("section", { class: "card", id: "entries", "aria-label": "Last entries" });
  const questionnaire = h("section", { class: "card", id: "questionnaire-step", "aria-label": "Questionnaire", hidden: true });
  const controls = h("section", { class: "card row", id: "controls", "aria-label": "Session controls" });
  const unsent = h("p", { class: "notice notice-warn", id: "unsent", hidden: true, role: "status" });
  const dialog = h("dialog", { id: "void-dialog", "aria-labelledby": "void-title" });

  replace(
    view,
    h("p", { class: "crumbs" }, h("a", { href: "#/studies" }, "Studies"), " / ", h("a", { href: `#/studies/${study.id}` }, `Study ${study.id}`), " / ", participant0.code),
    progress,
    h("div", { class: "session-grid" }, h("div", { class: "col-main" }, instruction, unsent, form, questionnaire, entries), h("div", { class: "col-side" }, familiarisation, chart, belief, controls)),
    dialog,
  );

  let state: State | null = null;
  let loading: Promise<void> | null = null;

  const load = (): Promise<void> => {
    loading ??= Promise.all([api.session(participantId), api.participant(participantId), api.demonstrations(participantId)])
      .then(([session, participant, demonstrations]) => {
        state = { session, participant, demonstrations, fetchedAt: performance.now() };
        render();
      })
      .catch((e: unknown) => {
        if (state === null) throw e;
        feedback.textContent = `Could not refresh from the server: ${errorText(e)}`;
      })
      .finally(() => {
        loading = null;
      });
    return loading;
  };

  // What the experimenter sees is what a correction or a step acts on (If-Match).
  const version = (): number => state?.session.version ?? 0;
  const failed = (e: unknown): void => {
    feedback.textContent = errorText(e);
    void load();
  };

  const mine = (): number => pending().filter((p) => p.participantId === participantId).length;

  const validate = (): ReturnType<typeof checkDistance> => {
    const check = checkDistance(input.value, limits);
    input.setAttribute("aria-invalid", String(check.kind === "error"));
    help.className = check.kind === "error" ? "help error" : check.kind === "ok" && check.warning ? "help warn" : "help";
    help.textContent =
      check.kind === "error" ? check.message : check.kind === "ok" && check.warning ? check.warning : "Metres from the robot's standing position. Enter records it.";
    record.disabled = check.kind !== "ok" || !accepting();
    return check;
  };

  const accepting = (): boolean => state !== null && (state.session.state === "familiarisation" || state.session.state === "block");

  const send = async (distance: number | null, version: number): Promise<void> => {
    enqueue(participantId, distance, version);
    input.value = "";
    validate();
    feedback.textContent = `Sending ${distance === null ? "an invalid throw" : metres(distance, 3)}…`;
    const result = await flush();
    const parts: string[] = [];
    const last = result.sent[result.sent.length - 1];
    if (last) {
      const d = last.demonstration;
      parts.push(`Recorded ${d.landing_distance_m === null ? "invalid throw" : metres(d.landing_distance_m, 3)}${d.valid ? "" : " (invalid)"}.`);
    }
    for (const r of result.rejected) parts.push(`Not stored: ${r.entry.landing_distance_m ?? "invalid throw"} — ${errorText(r.error)}.`);
    if (result.waiting > 0) parts.push("Not yet sent: kept on this device, retrying.");
    feedback.textContent = parts.join(" ");
    await load();
    input.focus();
  };

  form.addEventListener("submit", (event) => {
    event.preventDefault();
    const check = validate();
    if (check.kind === "ok" && state !== null && accepting()) void send(check.value, state.session.version);
    else if (check.kind === "empty") help.textContent = "Type the landing distance first";
  });
  input.addEventListener("input", () => validate());
  invalid.addEventListener("click", () => {
    if (state !== null && accepting()) void send(null, state.session.version);
  });

  const openVoid = (d: Demonstration): void => {
    const reason = h("input", { id: "void-reason", required: true, "aria-describedby": "void-help" });
    const again = h("input", { id: "void-reenter", inputmode: "decimal", autocomplete: "off" });
    const error = h("p", { class: "error", role: "alert", id: "void-error" });
    const reform = h(
      "form",
      { method: "dialog", novalidate: true },
      h("h2", { id: "void-title" }, `Void entry #${d.id} (${d.landing_distance_m === null ? "invalid throw" : metres(d.landing_distance_m, 3)})`),
      h("p", { id: "void-help", class: "muted" }, "Nothing is overwritten: the entry is kept, marked void, with your reason."),
      h("label", { for: "void-reason" }, "Reason (required)"),
      reason,
      h("label", { for: "void-reenter" }, "Re-enter the distance (m) — leave empty to void only"),
      again,
      error,
      h("div", { class: "row" }, h("button", { type: "submit", class: "primary", id: "void-confirm" }, "Void"), h("button", { type: "button", id: "void-cancel", onclick: () => dialog.close() }, "Cancel")),
    );
    reform.addEventListener("submit", (event) => {
      event.preventDefault();
      if (!reason.value.trim()) {
        error.textContent = "Give a reason for the correction";
        reason.focus();
        return;
      }
      let reEnter: number | undefined;
      if (again.value.trim()) {
        const check = checkDistance(again.value, limits);
        if (check.kind !== "ok") {
          error.textContent = check.kind === "error" ? check.message : "";
          again.focus();
          return;
        }
        reEnter = check.value;
      }
      api
        .correct(participantId, version(), d.id, reason.value.trim(), reEnter)
        .then(() => {
          dialog.close();
          feedback.textContent = `Entry #${d.id} voided${reEnter === undefined ? "" : ` and re-entered as ${metres(reEnter, 3)}`}.`;
          return load();
        })
        .catch((e: unknown) => {
          error.textContent = errorText(e);
          void load();
        });
    });
    replace(dialog, reform);
    dialog.showModal();
    reason.focus();
  };

  const renderProgress = (s: State): void => {
    const step = s.session.current_step;
    const next = s.session.next;
    const k = next.demonstration_number;
    replace(
      progress,
      h(
        "div",
        { class: "progress-head" },
        h("span", { class: "code" }, s.participant.code),
        h("span", { class: `state state-${s.session.state}`, id: "session-state" }, s.session.state),
        step?.condition ? h("span", { class: "pill" }, `Condition: ${step.condition}`) : null,
        step?.task ? h("span", { class: "pill" }, `Task: ${step.task}`) : null,
        k !== null && next.demonstrations_needed !== null && s.session.state === "block"
          ? h("span", { class: "pill strong", id: "k-of-n" }, `Demonstration ${Math.min(k, next.demonstrations_needed)} of ${next.demonstrations_needed}`)
          : null,
      ),
      h(
        "ol",
        { class: "steps", "aria-label": "Steps" },
        s.session.steps.map((st) => {
          const current = step?.index === st.index;
          const label = st.kind === "block" ? `${st.condition} · ${st.task}` : st.kind === "familiarisation" ? `practice · ${st.task}` : "questionnaire";
          const count = st.kind === "block" ? ` ${st.valid}/${study.protocol.demonstrations_per_block}` : "";
          return h("li", { class: `step ${st.complete ? "done" : ""} ${current ? "current" : ""}`, "aria-current": current ? "step" : null }, label + count);
        }),
      ),
    );
  };

  const renderInstruction = (s: State): void => {
    const next = s.session.next;
    const st = s.session.state;
    const where = next.base_position_m !== null
      ? h("p", { class: "where" }, `Robot base at ${metres(next.base_position_m)} — ${metres(next.robot_to_target_m)} from the target area`, next.clamped ? h("strong", {}, " (at its travel limit)") : null)
      : null;
    if (st === "familiarisation") {
      replace(instruction, h("p", { class: "kicker" }, `Familiarisation · ${title(next.task)} throwing`), h("p", { class: "headline", id: "headline" }, moveText(next)), where, h("p", {}, `Practice throws: the participant tries to land inside ${feature.low}–${feature.high} m.`));
    } else if (st === "block") {
      const bounds = next.target_interval_m;
      replace(
        instruction,
        h("p", { class: "kicker" }, `${title(next.condition)} collection · ${title(next.task)} throwing`),
        h("p", { class: "headline", id: "headline" }, moveText(next)),
        where,
        bounds
          ? h("p", { class: "target", id: "target-interval" }, `Aim for interval ${(next.target_interval ?? 0) + 1}: ${bounds[0].toFixed(2)}–${bounds[1].toFixed(2)} m`)
          : h("p", { class: "target", id: "target-interval" }, "Natural: the participant throws as they like"),
      );
    } else if (st === "questionnaire") {
      replace(instruction, h("p", { class: "kicker" }, "Questionnaire"), h("p", { class: "headline", id: "headline" }, "Hand over the questionnaire"), h("p", {}, "The session continues once the participant has submitted it."));
    } else if (st === "paused") {
      replace(instruction, h("p", { class: "kicker" }, "Paused"), h("p", { class: "headline", id: "headline" }, "Session paused"), h("p", {}, "Resume to continue where it stopped."));
    } else if (st === "done") {
      replace(instruction, h("p", { class: "kicker" }, "Done"), h("p", { class: "headline", id: "headline" }, "Session complete"), h("p", {}, h("a", { href: `#/studies/${study.id}` }, "Back to the study overview")));
    } else {
      replace(instruction, h("p", { class: "kicker" }, title(st)), h("p", { class: "headline", id: "headline" }, st === "withdrawn" ? "Participant withdrawn" : title(st)));
    }
  };

  let timer: number | undefined;
  const renderFamiliarisation = (s: State): void => {
    const f = s.session.next.familiarisation;
    window.clearInterval(timer);
    familiarisation.hidden = s.session.state !== "familiarisation" || f === null;
    if (familiarisation.hidden || f === null) return;
    const time = h("span", { id: "fam-timer", class: "timer" });
    const tick = (): void => {
      const elapsed = f.started_at === null ? 0 : f.elapsed_s + (performance.now() - s.fetchedAt) / 1000;
      const up = elapsed >= f.time_limit_s;
      time.textContent = `${clock(elapsed)} of ${clock(f.time_limit_s)}${up ? " — time is up: end the familiarisation" : ""}`;
      time.classList.toggle("warn", up);
    };
    tick();
    timer = window.setInterval(tick, 1000);
    replace(
      familiarisation,
      h("h2", {}, "Familiarisation"),
      h("p", { class: "fam-count" }, h("strong", { id: "fam-consecutive" }, `${f.consecutive_valid} of ${f.needed}`), " consecutive throws inside the valid area"),
      h("p", {}, `Throws so far: ${f.throws}. Timer: `, time, f.started_at === null ? " (starts with the first throw)" : ""),
      h(
        "button",
        {
          type: "button",
          id: "end-familiarisation",
          onclick: () => {
            api.step(participantId, version(), "familiarisation/end", "ended by the experimenter").then(() => load()).catch(failed);
          },
        },
        "End familiarisation now",
      ),
    );
  };

  const renderChart = (s: State): void => {
    const step = s.session.current_step;
    if (step === null || step.kind === "questionnaire") {
      replace(chart, h("h2", {}, "Landing distances"), h("p", { class: "muted" }, "No block in progress."));
      return;
    }
    const mineNow = s.demonstrations.filter((d) => d.step_index === step.index && d.voided_at === null);
    const counts = Array.from({ length: n }, () => 0);
    let outside = 0;
    for (const d of mineNow) {
      if (d.valid && d.interval !== null && d.interval < n) counts[d.interval] = (counts[d.interval] ?? 0) + 1;
      else outside += 1;
    }
    const isBlock = step.kind === "block";
    replace(
      chart,
      h("h2", {}, isBlock ? `This block: ${step.condition} · ${step.task}` : `Practice: ${step.task}`),
      histogram({ edges, counts, target: isBlock ? targetCounts(study, n) : null, outside, highlight: s.session.next.target_interval }),
    );
  };

  const renderBelief = (s: State): void => {
    const b = s.session.next.planner_belief;
    belief.hidden = b === null || b === undefined;
    if (b === null || b === undefined) return;
    const m = feature.interval;
    replace(
      belief,
      h("h2", {}, "What the planner believes about this teacher"),
      h(
        "dl",
        { class: "belief" },
        h("dt", {}, "Bias"),
        h("dd", { id: "belief-bias" }, `${signed(b.bias_mean)} ± ${b.bias_sd.toFixed(2)} intervals (${signed(b.bias_mean * m)} m; ${b.bias_mean < -0.005 ? "lands short" : b.bias_mean > 0.005 ? "lands long" : "on target"})`),
        h("dt", {}, "Spread"),
        h("dd", { id: "belief-spread" }, `${b.spread_mean.toFixed(2)} ± ${b.spread_sd.toFixed(2)} intervals (${(b.spread_mean * m).toFixed(2)} m)`),
        h("dt", {}, "From"),
        h("dd", { id: "belief-observations" }, `${Math.round(b.observations)} observed throw${Math.round(b.observations) === 1 ? "" : "s"}`),
      ),
    );
  };

  const renderEntries = (s: State): void => {
    const last = [...s.demonstrations].reverse().slice(0, 8);
    replace(
      entries,
      h("h2", {}, "Last entries"),
      last.length === 0
        ? h("p", { class: "muted" }, "No entry yet.")
        : h("div", { class: "scroll" }, h(
            "table",
            { class: "table", id: "entries-table" },
            h("thead", {}, h("tr", {}, h("th", {}, "#"), h("th", {}, "Step"), h("th", {}, "Distance"), h("th", {}, "Interval"), h("th", {}, "Status"), h("th", {}, ""))),
            h(
              "tbody",
              {},
              last.map((d) =>
                h(
                  "tr",
                  { class: d.voided_at ? "voided" : "", "data-id": d.id },
                  h("td", {}, d.id),
                  h("td", {}, `${d.phase === "block" ? d.condition : "practice"} · ${d.task}`),
                  h("td", { class: "num" }, d.landing_distance_m === null ? "—" : metres(d.landing_distance_m, 3)),
                  h("td", { class: "num" }, d.interval === null ? "—" : d.interval + 1),
                  h("td", {}, d.voided_at ? `void: ${d.void_reason ?? ""}` : d.valid ? "valid" : "invalid"),
                  h("td", {}, d.voided_at ? "" : h("button", { type: "button", class: "small", onclick: () => openVoid(d), "aria-label": `Void or re-enter entry ${d.id}` }, "Void / re-enter")),
                ),
              ),
            ),
          )),
    );
  };

  let qrFor: string | null = null;
  const renderQuestionnaire = (s: State): void => {
    questionnaire.hidden = s.session.state !== "questionnaire";
    if (questionnaire.hidden) return;
    const url = absolute(s.participant.questionnaire_url);
    if (qrFor === url) return;
    qrFor = url;
    const qr = h("div", { class: "qr", id: "qr", role: "img", "aria-label": "QR code of the questionnaire link" });
    QRCode.toString(url, { type: "svg", margin: 1, width: 220 })
      .then((svg: string) => {
        qr.innerHTML = svg; // generated by the qrcode library from the URL, not from the server's HTML
      })
      .catch(() => undefined);
    replace(
      questionnaire,
      h("h2", {}, "Questionnaire"),
      h("p", {}, "Hand the participant a tablet or phone with this link (or let them scan the code):"),
      h("p", {}, h("a", { href: url, target: "_blank", rel: "noopener", id: "questionnaire-link" }, url)),
      qr,
      h("button", { type: "button", onclick: () => void load() }, "Check whether it has been submitted"),
    );
  };

  const renderControls = (s: State): void => {
    const st = s.session.state;
    const act = (action: "pause" | "resume" | "withdraw", reason?: string): void => {
      api.step(participantId, version(), action, reason).then(() => load()).catch(failed);
    };
    replace(
      controls,
      st === "paused"
        ? h("button", { type: "button", id: "resume", onclick: () => act("resume") }, "Resume")
        : st === "done" || st === "withdrawn"
          ? null
          : h("button", { type: "button", id: "pause", onclick: () => act("pause") }, "Pause"),
      st === "done" || st === "withdrawn"
        ? null
        : h(
            "button",
            {
              type: "button",
              class: "danger",
              id: "withdraw",
              onclick: () => {
                const reason = window.prompt("Withdraw this participant (final). Reason:");
                if (reason?.trim()) act("withdraw", reason.trim());
              },
            },
            "Withdraw participant",
          ),
      h("a", { href: "/viz", target: "_blank", rel: "noopener" }, "3D view"),
    );
  };

  const renderUnsent = (): void => {
    const count = mine();
    unsent.hidden = count === 0;
    unsent.textContent = count === 0 ? "" : `${count} ${count === 1 ? "entry" : "entries"} of this participant not yet sent — the instruction above updates once they reach the server.`;
  };

  const render = (): void => {
    if (state === null) return;
    renderProgress(state);
    renderInstruction(state);
    renderFamiliarisation(state);
    renderChart(state);
    renderBelief(state);
    renderEntries(state);
    renderQuestionnaire(state);
    renderControls(state);
    renderUnsent();
    form.hidden = !accepting();
    invalid.disabled = !accepting();
    validate();
  };

  await load();
  input.focus();

  // The server is the truth: refresh on focus, when the queue changes and every few seconds.
  const poll = window.setInterval(() => {
    if (document.visibilityState === "visible" && !dialog.open) void load();
  }, 4000);
  const onFocus = (): void => void load();
  window.addEventListener("focus", onFocus);
  const unsubscribe = onQueueChange(() => {
    renderUnsent();
    if (mine() === 0) void load();
  });
  return () => {
    window.clearInterval(poll);
    window.clearInterval(timer);
    window.removeEventListener("focus", onFocus);
    unsubscribe();
  };
}
