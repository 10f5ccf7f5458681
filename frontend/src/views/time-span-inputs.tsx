// The since/until fields and the submit button both audit filter forms end with (read by
// ./audit-filters: the browser's local time, sent as instants).
import { t } from "../i18n";

export function TimeSpanInputs() {
  return (
    <>
      <label>
        {t("audit.since")} <input name="since" type="datetime-local" step={1} />
      </label>
      <label>
        {t("audit.until")} <input name="until" type="datetime-local" step={1} />
      </label>
      <button type="submit">{t("measurements.filter")}</button>
    </>
  );
}
