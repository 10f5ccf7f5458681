// The settings tab: language, units, the 3D view and the live plot's window, each
// remembered in this browser and applied at once (one redraw of every view); for an admin,
// also the robots the console drives (views/robot-register.tsx).
import { language, LANGUAGES, setLanguage, t, type Language } from "../i18n";
import { PLOT_WINDOWS_S, settings, updateSettings } from "../settings";
import { RobotRegister } from "./robot-register";

/** Each language by its own name, whatever the page's language. */
const ENDONYMS: Record<Language, string> = { en: "English", zh: "中文" };


function Choice<V extends string | number>(props: {
  name: string;
  label: string;
  value: V;
  options: Array<[V, string]>;
  onChange: (value: V) => void;
}) {
  return (
    <label class="setting">
      <span>{props.label}</span>
      <select
        name={props.name}
        value={String(props.value)}
        onChange={(e) => {
          const raw = (e.currentTarget as HTMLSelectElement).value;
          const picked = props.options.find(([v]) => String(v) === raw);
          if (picked) props.onChange(picked[0]);
        }}
      >
        {props.options.map(([v, text]) => (
          <option value={String(v)}>{text}</option>
        ))}
      </select>
    </label>
  );
}

function windowName(seconds: number): string {
  return seconds === 0 ? t("settings.wholeSession") : t("settings.minutes", { n: seconds / 60 });
}

export function SettingsView() {
  const s = settings();
  return (
    <>
      <section class="panel settings-panel">
        <h2>{t("settings.title")}</h2>
        <form class="settings-form" onSubmit={(e) => e.preventDefault()}>
          <Choice
            name="language"
            label={t("settings.language")}
            value={language()}
            options={LANGUAGES.map((l) => [l, ENDONYMS[l]])}
            onChange={(l) => setLanguage(l)}
          />
          <Choice
            name="speed_unit"
            label={t("settings.speed")}
            value={s.speedUnit}
            options={[
              ["mps", t("settings.speedMps")],
              ["kmh", t("settings.speedKmh")],
            ]}
            onChange={(speedUnit) => updateSettings({ speedUnit })}
          />
          <Choice
            name="chainage"
            label={t("settings.chainage")}
            value={s.chainage}
            options={[
              ["stake", t("settings.stake")],
              ["metres", t("settings.metres")],
            ]}
            onChange={(chainage) => updateSettings({ chainage })}
          />
          <Choice
            name="scene3d"
            label={t("settings.scene")}
            value={s.scene3d ? "on" : "off"}
            options={[
              ["on", t("settings.sceneOn")],
              ["off", t("settings.sceneOff")],
            ]}
            onChange={(v) => updateSettings({ scene3d: v === "on" })}
          />
          <Choice
            name="plot_window_s"
            label={t("settings.plotWindow")}
            value={s.plotWindowS}
            options={PLOT_WINDOWS_S.map((w) => [w, windowName(w)])}
            onChange={(plotWindowS) => updateSettings({ plotWindowS })}
          />
        </form>
        <p class="hint">{t("settings.remembered")}</p>
      </section>
      <RobotRegister />
    </>
  );
}
