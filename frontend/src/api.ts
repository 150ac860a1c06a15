// The pages' client of the study server's REST API: every call a page makes, each typed by the
// generated `paths` and `components` of the server's OpenAPI document (api-schema.ts, `make
// api-types`); the transport, errors and token are in api-client.ts.

import { answer, etag, outside, signedIn, tokenless } from "./api-client";
import type { components, paths } from "./api-schema";

export type { FieldError } from "./api-client";
export { ApiError, getToken, setToken, whenUnauthorised } from "./api-client";

type Schemas = components["schemas"];

/** A protocol as the server accepts it; fields with a server-side default may be left out. */
export type Protocol = Schemas["Protocol"];
export type Target = Schemas["Target"];
export type PlannerSpec = Schemas["PlannerSpec"];
/** The server types a study's stored protocol as a plain object; it is a validated protocol. */
export type Study = Omit<Schemas["StudyOut"], "protocol"> & { protocol: Protocol };
/** A study's planner: ready, being solved off the request path, or failed (with the reason). */
export type PlannerStatus = Schemas["PlannerStatusOut"];
export type StudyIn = Schemas["StudyIn"];
/** A rename and/or archiving (``archived: false`` unarchives). */
export type StudyPatch = Schemas["StudyPatchIn"];
export type Participant = Schemas["ParticipantOut"];
/** A participant with the demographics typed at enrolment (the list leaves them out). */
export type ParticipantDetail = Schemas["ParticipantDetailOut"];
export type ParticipantIn = Schemas["ParticipantIn"];
export type DemographicsIn = Schemas["DemographicsIn"];

/** The adaptive planner's belief, which the server types as a mapping of names to numbers. */
export interface PlannerBelief {
  bias_mean: number;
  bias_sd: number;
  spread_mean: number;
  spread_sd: number;
  observations: number;
}

export type Instruction = Omit<Schemas["InstructionOut"], "planner_belief"> & { planner_belief?: PlannerBelief | null };
/** ``version`` advances with every write to the participant; it is sent back as If-Match. */
export type Session = Omit<Schemas["SessionOut"], "next"> & { next: Instruction };
export type Demonstration = Schemas["DemonstrationOut"];
export type DemonstrationIn = Schemas["DemonstrationIn"];
export type SubmissionIn = Schemas["SubmissionIn"];
export type Submission = Schemas["SubmissionOut"];
/** The station's robot as a session shows it (null in a session: no robot attached). */
export type RobotStatus = Schemas["RobotOut"];
/** The robot attached to the station (``url`` null: none). */
export type StationRobot = Schemas["StationRobotOut"];
/** What a station showed when an entry was typed: kept with a refused entry. */
export type ShownInstruction = Schemas["ShownInstruction"];
export type RefusedEntryIn = Schemas["RefusedEntryIn"];
/** A queued entry the server refused, open until re-entered or dismissed. */
export type RefusedEntry = Schemas["RefusedEntryOut"];

export type QuestionnaireView = Schemas["QuestionnaireOut"];
/** A condition's briefing recorded as shown at the start of a block. */
export type Briefing = Schemas["BriefingOut"];
/** Whether a questionnaire answer is left out of the analysis, and every decision on it. */
export type Exclusion = Schemas["ExclusionOut"];

/** The JSON export (``GET /api/studies/{id}/export?format=json``). */
export type ExportJson = Schemas["StudyExportOut"];
export type ExportParticipant = Schemas["ExportedParticipantOut"];
export type Summary = Schemas["SummaryOut"];
/** A t-test natural vs active; a degenerate test has null statistics. */
export type Comparison = Schemas["ComparisonOut"];
export type TaskAnalysis = Schemas["TaskAnalysisOut"];
export type ComparedGroups = Schemas["ComparedGroupsOut"];
/** GET /api/studies/{id}/analysis (participant keys are enrolment numbers as strings). */
export type StudyAnalysis = Schemas["StudyAnalysisOut"];

/** The steps the experimenter takes by hand, each a POST with an optional reason. */
type StepAction = "familiarisation/end" | "pause" | "resume" | "withdraw";

/** A voided throw typed again: its distance and, over two features, its lateral offset. */
export type ReEntry = Pick<Schemas["DemonstrationIn"], "landing_distance_m" | "lateral_offset_m">;

/** Where a queued throw goes: its key, the version it expects and the entry queued before it. */
export interface Placement {
  key: string;
  /** The session version it was typed against (absent: sent without If-Match). */
  expectedVersion?: number;
  /** The key of the participant's entry queued before it, or "none". */
  predecessor: string;
}

export type ExportFormat = "csv" | "json" | "paper" | "questionnaire";

/** The headers a route takes, as the document names them (a renamed one fails `tsc`). */
type HeadersOf<P extends keyof paths> = paths[P] extends { post: { parameters: { header?: infer H } } }
  ? NonNullable<H>
  : never;
type ThrowHeaders = HeadersOf<"/api/participants/{participant_id}/demonstrations">;
type StepHeaders = HeadersOf<"/api/participants/{participant_id}/pause">;
type CorrectionHeaders = HeadersOf<"/api/participants/{participant_id}/demonstrations/{demonstration_id}/correction">;

/** The If-Match header of a write made from the session at ``version``. */
function ifMatch(version: number): StepHeaders & CorrectionHeaders {
  return { "If-Match": etag(version) };
}
type ExportQuery = NonNullable<paths["/api/studies/{study_id}/export"]["get"]["parameters"]["query"]>;

const participant = (id: number) => ({ path: { participant_id: id } });
const study = (id: number) => ({ path: { study_id: id } });

function step(id: number, version: number, action: StepAction, reason?: string): Promise<Session> {
  const header: StepHeaders = ifMatch(version);
  const params = { path: { participant_id: id }, header };
  const body: Schemas["ReasonIn"] = reason === undefined ? {} : { reason };
  const sent =
    action === "familiarisation/end"
      ? signedIn.POST("/api/participants/{participant_id}/familiarisation/end", { params, body })
      : action === "pause"
        ? signedIn.POST("/api/participants/{participant_id}/pause", { params, body })
        : action === "resume"
          ? signedIn.POST("/api/participants/{participant_id}/resume", { params, body })
          : signedIn.POST("/api/participants/{participant_id}/withdraw", { params, body });
  return answer(sent) as Promise<Session>;
}

export const api = {
  login: (username: string, password: string) =>
    answer(tokenless.POST("/api/auth/login", { body: { username, password } })),
  /** Revokes the token this browser holds (the server forgets it at once). */
  logout: () => answer(signedIn.POST("/api/auth/logout")),
  /** The studies that are not archived; with ``includeArchived`` every study. */
  studies: (includeArchived = false) =>
    answer(
      signedIn.GET("/api/studies", { params: { query: includeArchived ? { include_archived: true } : {} } }),
    ) as Promise<Study[]>,
  updateStudy: (id: number, body: StudyPatch) =>
    answer(signedIn.PATCH("/api/studies/{study_id}", { params: study(id), body })) as Promise<Study>,
  study: (id: number) => answer(signedIn.GET("/api/studies/{study_id}", { params: study(id) })) as Promise<Study>,
  createStudy: (body: StudyIn) => answer(signedIn.POST("/api/studies", { body })) as Promise<Study>,
  participants: (studyId: number) =>
    answer(signedIn.GET("/api/studies/{study_id}/participants", { params: study(studyId) })),
  enrol: (studyId: number, body: ParticipantIn) =>
    answer(signedIn.POST("/api/studies/{study_id}/participants", { params: study(studyId), body })),
  exportJson: (studyId: number) =>
    answer(
      signedIn.GET("/api/studies/{study_id}/export", {
        params: { path: { study_id: studyId }, query: { format: "json" } },
      }),
    ),
  /** An export as the file the server names (``Content-Disposition``), whatever its format. */
  exportFile: async (studyId: number, format: ExportFormat) => {
    const query: ExportQuery = { format };
    const params = { path: { study_id: studyId }, query };
    const sent = signedIn.GET("/api/studies/{study_id}/export", {
      params,
      parseAs: "blob",
      headers: { Accept: "*/*" },
    });
    const file = await answer(sent);
    return { file, disposition: (await sent).response.headers.get("Content-Disposition") ?? "" };
  },
  analysis: (studyId: number) => answer(signedIn.GET("/api/studies/{study_id}/analysis", { params: study(studyId) })),
  participant: (id: number) => answer(signedIn.GET("/api/participants/{participant_id}", { params: participant(id) })),
  session: (id: number) =>
    answer(signedIn.GET("/api/participants/{participant_id}/session", { params: participant(id) })) as Promise<Session>,
  demonstrations: (id: number) =>
    answer(signedIn.GET("/api/participants/{participant_id}/demonstrations", { params: participant(id) })),
  /** Store a queued throw in its place (see queue.ts): Idempotency-Key, If-Match, Queue-Predecessor. */
  submit: (id: number, placement: Placement, body: SubmissionIn) => {
    const header: ThrowHeaders = {
      "Idempotency-Key": placement.key,
      "Queue-Predecessor": placement.predecessor,
      "If-Match": placement.expectedVersion === undefined ? undefined : etag(placement.expectedVersion),
    };
    const params = { path: { participant_id: id }, header };
    return answer(signedIn.POST("/api/participants/{participant_id}/demonstrations", { params, body }));
  },
  correct: (id: number, version: number, demonstrationId: number, reason: string, reEnter: ReEntry | undefined) =>
    answer(
      signedIn.POST("/api/participants/{participant_id}/demonstrations/{demonstration_id}/correction", {
        params: {
          path: { participant_id: id, demonstration_id: demonstrationId },
          header: ifMatch(version),
        },
        body: reEnter === undefined ? { reason } : { reason, re_enter: reEnter },
      }),
    ),
  step,
  refusedEntries: (id: number) =>
    answer(signedIn.GET("/api/participants/{participant_id}/refused-entries", { params: participant(id) })),
  recordRefusal: (id: number, body: RefusedEntryIn) =>
    answer(signedIn.POST("/api/participants/{participant_id}/refused-entries", { params: participant(id), body })),
  dismissRefusal: (id: number, refusalId: number, reason: string) =>
    answer(
      signedIn.POST("/api/participants/{participant_id}/refused-entries/{refusal_id}/dismissal", {
        params: { path: { participant_id: id, refusal_id: refusalId } },
        body: { reason },
      }),
    ),
  /** Store a refused entry's throw, from where it was thrown, closing the refusal with it. */
  reEnter: (id: number, version: number, key: string, body: SubmissionIn) => {
    const header: ThrowHeaders = { "If-Match": etag(version), "Idempotency-Key": key };
    return answer(
      signedIn.POST("/api/participants/{participant_id}/demonstrations", {
        params: { path: { participant_id: id }, header },
        body,
      }),
    );
  },
  briefings: (id: number) =>
    answer(signedIn.GET("/api/participants/{participant_id}/briefings", { params: participant(id) })),
  /** Record a block's briefing as shown (once: recording it again stores nothing). */
  recordBriefing: (id: number, stepIndex: number) =>
    answer(
      signedIn.POST("/api/participants/{participant_id}/briefings", {
        params: participant(id),
        body: { step_index: stepIndex },
      }),
    ),
  /** Exclude a questionnaire answer from the analysis (``exclude``), or count it again. */
  exclusion: (id: number, exclude: boolean, reason: string) => {
    const request = { params: participant(id), body: { reason } };
    const path = "/api/participants/{participant_id}/questionnaire/exclusion";
    return answer(exclude ? signedIn.POST(path, request) : signedIn.DELETE(path, request));
  },
  /** Start (``on``) or stop the station robot's kinesthetic recording of the session's next throw. */
  recording: (id: number, on: boolean) => {
    const path = "/api/participants/{participant_id}/robot/recording";
    const request = { params: participant(id) };
    return answer(on ? signedIn.POST(path, request) : signedIn.DELETE(path, request));
  },
  /** The robot attached to the station; attaching replaces it, detaching releases it. */
  stationRobot: () => answer(signedIn.GET("/api/station/robot")),
  attachRobot: (url: string) => answer(signedIn.PUT("/api/station/robot", { body: { url } })),
  detachRobot: () => answer(signedIn.DELETE("/api/station/robot")),
  questionnaire: (token: string) =>
    answer(tokenless.GET("/api/questionnaire/{token}", { params: { path: { token } } })),
  answer: (token: string, answers: Record<string, number>) =>
    answer(tokenless.POST("/api/questionnaire/{token}", { params: { path: { token } }, body: { answers } })),
  /** Make the 3D page follow ``participantId`` (a route of the 3D page, not of the API). */
  followInViz: (participantId: number) => outside(`/viz/follow?participant=${participantId}`, "POST"),
};
