// The robots the console drives, for admins (in the settings tab): the deployment's, shown
// read-only, and the register's, which an admin adds, edits (URL, a new token), disables,
// enables and removes. A token is typed once and never shown again: the backend sends only
// that one is set and its last two characters. Operators and viewers do not see this
// section (the backend answers them 403 anyway). The link column is live, from the store.
import { useEffect, useState } from "preact/hooks";
import { api, ApiError } from "../api";
import { may, onUserChange } from "../auth";
import type { RegisterEntry } from "../backend-types";
import { t, type MessageKey } from "../i18n";
import { store } from "../state";
import { fieldsOf, HeaderRow } from "./paged-list";

const PATH = "/api/fleet/robots";
const COLUMNS: MessageKey[] = [
  "register.robotId",
  "register.url",
  "register.source",
  "register.enabled",
  "register.token",
  "register.link",
  "register.addedBy",
  "register.actions",
];

// Signing in or out changes whether this section shows.
onUserChange(() => store.changed());

function message(err: unknown): string {
  return err instanceof ApiError ? err.message : String(err);
}

function linkText(entry: RegisterEntry): string {
  const live = store.robots.get(entry.robot_id);
  if (!live || (entry.source === "register" && (!entry.enabled || entry.shadowed))) {
    return t("register.notLinked");
  }
  if (live.connected) return t("register.connected");
  return live.link_state === "lost" ? t("register.lost") : t("register.connecting");
}

function tokenText(entry: RegisterEntry): string {
  if (entry.source === "deployment") return t("register.tokenDeployment");
  return entry.token_hint ? t("register.tokenSet", { hint: entry.token_hint }) : t("register.tokenSetPlain");
}

type Change = (path: string, method: "PATCH" | "DELETE", body?: Record<string, unknown>) => Promise<boolean>;

function EditForm({ entry, change, done }: { entry: RegisterEntry; change: Change; done: () => void }) {
  const submit = async (e: SubmitEvent) => {
    e.preventDefault();
    const fields = fieldsOf(e.currentTarget as HTMLFormElement);
    const body: Record<string, string> = {};
    if (fields.url && fields.url !== entry.url) body.url = fields.url;
    if (fields.token) body.token = fields.token;
    if (Object.keys(body).length === 0 || (await change(entry.robot_id, "PATCH", body))) done();
  };
  return (
    <form class="inline" data-action="edit-robot" onSubmit={(e) => void submit(e)}>
      <input name="url" defaultValue={entry.url} size={24} aria-label={t("register.url")} />
      <input
        name="token"
        type="password"
        autocomplete="new-password"
        placeholder={t("register.newToken")}
        aria-label={t("register.newToken")}
        size={14}
      />
      <button type="submit">{t("register.save")}</button>
      <button type="button" onClick={done}>
        {t("register.cancel")}
      </button>
    </form>
  );
}

function Actions({ entry, change }: { entry: RegisterEntry; change: Change }) {
  const [mode, setMode] = useState<"idle" | "edit" | "remove">("idle");
  if (entry.source === "deployment") return <span class="hint">{t("register.readOnly")}</span>;
  if (mode === "edit") return <EditForm entry={entry} change={change} done={() => setMode("idle")} />;
  if (mode === "remove") {
    return (
      <span class="confirm">
        {t("register.confirmRemove", { id: entry.robot_id })}{" "}
        <button type="button" data-action="confirm-remove" onClick={() => void change(entry.robot_id, "DELETE")}>
          {t("register.removeYes")}
        </button>
        <button type="button" onClick={() => setMode("idle")}>
          {t("register.removeNo")}
        </button>
      </span>
    );
  }
  return (
    <span class="actions">
      <button type="button" data-action="edit" onClick={() => setMode("edit")}>
        {t("register.edit")}
      </button>
      <button
        type="button"
        data-action={entry.enabled ? "disable" : "enable"}
        onClick={() => void change(entry.robot_id, "PATCH", { enabled: !entry.enabled })}
      >
        {entry.enabled ? t("register.disable") : t("register.enable")}
      </button>
      <button type="button" data-action="remove" onClick={() => setMode("remove")}>
        {t("register.remove")}
      </button>
    </span>
  );
}

function Row({ entry, change }: { entry: RegisterEntry; change: Change }) {
  const live = store.robots.get(entry.robot_id);
  return (
    <tr data-robot-id={entry.robot_id} data-source={entry.source}>
      <td>{entry.robot_id}</td>
      <td>{entry.url}</td>
      <td>{entry.source === "deployment" ? t("register.fromDeployment") : t("register.fromRegister")}</td>
      <td data-field="enabled">{entry.enabled ? t("register.yes") : t("register.no")}</td>
      <td data-field="token">{tokenText(entry)}</td>
      <td data-field="link" data-connected={String(Boolean(live?.connected))}>
        {linkText(entry)}
      </td>
      <td>{entry.added_by ?? "—"}</td>
      <td>
        <Actions entry={entry} change={change} />
      </td>
    </tr>
  );
}

function AddForm({ add }: { add: (body: Record<string, unknown>) => Promise<boolean> }) {
  const submit = async (e: SubmitEvent) => {
    e.preventDefault();
    const form = e.currentTarget as HTMLFormElement;
    const fields = fieldsOf(form);
    const enabled = (form.elements.namedItem("enabled") as HTMLInputElement).checked;
    if (await add({ robot_id: fields.robot_id, url: fields.url, token: fields.token, enabled })) form.reset();
  };
  return (
    <form class="register-add" data-action="add-robot" onSubmit={(e) => void submit(e)}>
      <label>
        <span>{t("register.robotId")}</span>
        <input name="robot_id" required maxLength={64} pattern="[A-Za-z0-9._:\-]+" size={10} />
      </label>
      <label>
        <span>{t("register.url")}</span>
        <input name="url" required placeholder="http://10.0.0.7:8100" size={24} />
      </label>
      <label>
        <span>{t("register.token")}</span>
        <input name="token" type="password" required minLength={8} autocomplete="new-password" size={14} />
      </label>
      <label>
        <input name="enabled" type="checkbox" defaultChecked />
        <span>{t("register.enabled")}</span>
      </label>
      <button type="submit">{t("register.add")}</button>
    </form>
  );
}

function RegisterPanel() {
  const [entries, setEntries] = useState<RegisterEntry[] | null>(null);
  const [error, setError] = useState<string | null>(null);
  const load = async () => {
    try {
      setEntries((await api.get<{ data: RegisterEntry[] }>(PATH)).data);
    } catch (err) {
      setError(message(err));
    }
  };
  useEffect(() => void load(), []);
  const attempt = async (request: () => Promise<unknown>) => {
    setError(null);
    try {
      await request();
      return true;
    } catch (err) {
      setError(message(err));
      return false;
    } finally {
      await load();
    }
  };
  const change: Change = (robotId, method, body) => {
    const path = `${PATH}/${encodeURIComponent(robotId)}`;
    return attempt(() => (method === "DELETE" ? api.delete(path) : api.patch(path, body)));
  };
  const add = (body: Record<string, unknown>) => attempt(() => api.post(PATH, body));
  return (
    <section class="panel register-panel" id="robot-register">
      <h2>{t("register.title")}</h2>
      <p class="hint">{t("register.hint")}</p>
      <table class="grid register">
        <HeaderRow keys={COLUMNS} />
        <tbody>
          {entries === null ? (
            <tr>
              <td colSpan={COLUMNS.length}>{t("register.loading")}</td>
            </tr>
          ) : entries.length === 0 ? (
            <tr>
              <td colSpan={COLUMNS.length}>{t("register.empty")}</td>
            </tr>
          ) : (
            entries.map((e) => <Row key={`${e.source}:${e.robot_id}`} entry={e} change={change} />)
          )}
        </tbody>
      </table>
      {error && (
        <p class="error" lang="en" role="alert">
          {error}
        </p>
      )}
      <AddForm add={add} />
    </section>
  );
}

/** The admin's robots section; nothing for anybody else. */
export function RobotRegister() {
  return may("admin") ? <RegisterPanel /> : null;
}
