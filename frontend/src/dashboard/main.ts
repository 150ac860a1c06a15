// The experimenter dashboard: sign-in, studies, study overview and the run-a-session view.

import "../style.css";
import { ApiError, api, getToken, setToken, whenUnauthorised } from "../api";
import { h, replace } from "../dom";
import { flush, onQueueChange, type Pending, refusedHere, unsent } from "../queue";
import { renderSession } from "./session";
import { renderStudies, renderStudy } from "./studies";
import { followInViz, vizLink } from "./viz-link";

const root = document.getElementById("app") as HTMLElement;
const STUDY_ROUTE = /^#\/studies\/(\d+)$/;
const SESSION_ROUTE = /^#\/participants\/(\d+)$/;

/** Cleanup of the current view (timers, listeners). */
let teardown: (() => void) | null = null;

export function go(hash: string): void {
  if (location.hash === hash) void route();
  else location.hash = hash;
}

function entries(n: number): string {
  return n === 1 ? "entry" : "entries";
}

/** The notice's part on the entries still to be sent (none when there are none). */
function waitingParts(waiting: Pending[]): (HTMLElement | string)[] {
  if (waiting.length === 0) return [];
  const last = waiting.at(-1);
  const reason = last?.lastError ? ` (${last.lastError})` : "";
  return [
    h("strong", {}, `${waiting.length} ${entries(waiting.length)} not yet sent`),
    ` — kept on this device and retried automatically${reason}. `,
  ];
}

/** The notice's part on the refused entries whose refusal the server does not hold yet. */
function refusedParts(refused: Pending[]): (HTMLElement | string)[] {
  if (refused.length === 0) return [];
  return [
    h("strong", {}, `${refused.length} refused ${entries(refused.length)} not stored`),
    " — kept on this device until the server records the refusal (see the participant's page). ",
  ];
}

function pendingNotice(): HTMLElement {
  const notice = h("div", {
    id: "pending-notice",
    class: "notice notice-warn",
    role: "status",
    "aria-live": "polite",
    hidden: true,
  });
  const refresh = (): void => {
    const waiting = unsent();
    const refused = refusedHere();
    notice.hidden = waiting.length === 0 && refused.length === 0;
    if (notice.hidden) return;
    replace(
      notice,
      ...waitingParts(waiting),
      ...refusedParts(refused),
      h("button", { type: "button", class: "link", onclick: () => void flush() }, "Retry now"),
    );
  };
  onQueueChange(refresh);
  refresh();
  return notice;
}

function layout(participantId: number | null): HTMLElement {
  const main = h("main", { id: "view" });
  replace(
    root,
    h(
      "header",
      { class: "topbar" },
      h("a", { href: "#/studies", class: "brand" }, "demoshape"),
      h(
        "nav",
        { "aria-label": "Main" },
        h("a", { href: "#/studies" }, "Studies"),
        h("a", { href: "/docs", target: "_blank", rel: "noopener" }, "API docs"),
        vizLink(participantId),
        h(
          "button",
          {
            type: "button",
            class: "link",
            onclick: () => {
              // Revoked on the server first; forgotten here whatever the answer (offline, say).
              void api
                .logout()
                .catch(() => undefined)
                .finally(() => {
                  setToken(null);
                  go("#/login");
                });
            },
          },
          "Sign out",
        ),
      ),
    ),
    pendingNotice(),
    main,
  );
  return main;
}

function renderLogin(): void {
  const error = h("p", { class: "error", role: "alert", id: "login-error" });
  const username = h("input", {
    id: "username",
    name: "username",
    autocomplete: "username",
    required: true,
    value: "admin",
  });
  const password = h("input", {
    id: "password",
    name: "password",
    type: "password",
    autocomplete: "current-password",
    required: true,
  });
  const form = h(
    "form",
    { class: "card login", "aria-labelledby": "login-title" },
    h("h1", { id: "login-title" }, "demoshape — experimenter sign-in"),
    h("label", { for: "username" }, "Username"),
    username,
    h("label", { for: "password" }, "Password"),
    password,
    error,
    h("button", { type: "submit", class: "primary" }, "Sign in"),
    h(
      "p",
      { class: "muted" },
      "The admin's password was printed by the server on its first start (or set in DEMOSHAPE_ADMIN_PASSWORD).",
    ),
  );
  form.addEventListener("submit", (event) => {
    event.preventDefault();
    error.textContent = "";
    api
      .login(username.value, password.value)
      .then(({ token }) => {
        setToken(token);
        go("#/studies");
        void flush(); // entries kept while signed out go now
      })
      .catch((e: unknown) => {
        error.textContent =
          e instanceof ApiError && e.status === 401 ? "Wrong username or password" : String((e as Error).message);
      });
  });
  replace(root, h("main", { id: "view", class: "centred" }, form));
  password.focus();
}

async function route(): Promise<void> {
  teardown?.();
  teardown = null;
  const hash = location.hash || "#/studies";
  if (getToken() === null || hash === "#/login") {
    if (getToken() !== null) setToken(null);
    renderLogin();
    return;
  }
  const study = STUDY_ROUTE.exec(hash);
  const session = SESSION_ROUTE.exec(hash);
  const view = layout(session ? Number(session[1]) : null);
  if (session) followInViz(Number(session[1]));
  try {
    if (study) teardown = await renderStudy(view, Number(study[1]));
    else if (session) teardown = await renderSession(view, Number(session[1]));
    else teardown = await renderStudies(view);
  } catch (error) {
    if (error instanceof ApiError && error.status === 401) return;
    replace(
      view,
      h(
        "div",
        { class: "card" },
        h("p", { class: "error", role: "alert" }, `Could not load this page: ${(error as Error).message}`),
        h("button", { type: "button", onclick: () => void route() }, "Try again"),
      ),
    );
  }
}

whenUnauthorised(() => {
  setToken(null);
  if (location.hash !== "#/login") go("#/login");
});

window.addEventListener("hashchange", () => void route());
void route();
void flush();
