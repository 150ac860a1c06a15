// The "3D view" links. Each opens the 3D page on the participant of the page it is on; once
// this tab has opened the 3D page, each session page shown here tells the server whom it
// shows, and the 3D page follows. A tab that never opened it (another station) sends nothing.

import { api } from "../api";
import { h } from "../dom";

const OPENED = "demoshape.viz-opened";

/** The link to the 3D page, on `participantId` when the page shows one. */
export function vizLink(participantId: number | null): HTMLAnchorElement {
  const href = participantId === null ? "/viz/" : `/viz/?participant=${participantId}`;
  return h(
    "a",
    { href, target: "_blank", rel: "noopener", onclick: () => sessionStorage.setItem(OPENED, "1") },
    "3D view",
  );
}

/** Make the 3D page follow `participantId` if this tab opened it (errors change nothing here). */
export function followInViz(participantId: number): void {
  if (sessionStorage.getItem(OPENED) === null) return;
  api.followInViz(participantId).catch(() => undefined);
}
