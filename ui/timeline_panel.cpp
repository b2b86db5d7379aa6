// The Timeline panel: transport (play/pause, loop mode, speed, frames or seconds, achieved fps),
// the ruler with the playhead and the model's window, takes on tracks, and the range tools:
// drag on a take to mask frames, Regenerate them from a new prompt; Ctrl+click a second take to
// bridge the two with Transition. Wheel zooms (Ctrl finer, Shift faster), right-drag pans,
// dragging on the ruler scrubs.
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ui/studio_ui.h"

namespace xmogen::ui {

namespace {
constexpr float kRulerHeight = 24, kTrackHeight = 26;
}

float StudioUi::timelineX(double frame) const {
  return ruler_.x + static_cast<float>(controller_.timeline.frameToX(frame));
}

void StudioUi::timelinePanel() {
  beginPanel("Timeline", layout_.timeline, ImGuiWindowFlags_NoScrollbar);
  PlaybackController& playback = controller_.playback;
  const Take* take = controller_.selectedTake();

  // Transport.
  if (ImGui::Button("|<")) playback.toStart();
  ImGui::SameLine();
  if (ImGui::Button("<")) playback.stepFrames(-1);
  ImGui::SameLine();
  if (ImGui::Button(playback.playing() ? "Pause" : "Play", {52, 0})) playback.togglePlay();
  ImGui::SameLine();
  if (ImGui::Button(">")) playback.stepFrames(1);
  ImGui::SameLine();
  if (ImGui::Button(">|")) playback.toEnd();
  ImGui::SameLine();
  int mode = static_cast<int>(playback.mode());
  ImGui::SetNextItemWidth(100);
  if (ImGui::Combo("##mode", &mode, "once\0loop\0ping-pong\0"))
    playback.setMode(static_cast<LoopMode>(mode));
  ImGui::SameLine();
  float speed = static_cast<float>(playback.speed());
  ImGui::SetNextItemWidth(110);
  if (ImGui::SliderFloat("speed", &speed, 0.25f, 2.0f, "%.2fx")) playback.setSpeed(speed);
  ImGui::SameLine();
  ImGui::Checkbox("seconds", &show_seconds_);
  ImGui::SameLine();
  ImGui::TextDisabled("%.0f fps", ImGui::GetIO().Framerate);
  const std::optional<Mask>& mask = controller_.project().mask;
  if (mask) {
    ImGui::SameLine();
    ImGui::Text("| mask %d-%d", mask->begin, mask->end);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(220);
    ImGui::InputTextWithHint("##regen", "new prompt for the masked frames", &regen_prompt_);
    ImGui::SameLine();
    if (ImGui::Button("Regenerate")) {
      // An empty field regenerates with the masked take's own prompt.
      const Take* masked = controller_.project().find(mask->take);
      controller_.regenerateMask(regen_prompt_.empty() && masked ? masked->prompt : regen_prompt_,
                                 request_.seed, request_.quality);
    }
    ImGui::SameLine();
    if (ImGui::Button("Clear mask")) controller_.clearMask();
  }
  if (take && second_take_ && second_take_ != take->id &&
      controller_.project().find(second_take_)) {
    ImGui::SameLine();
    ImGui::Text("| to take %d:", second_take_);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(80);
    ImGui::SliderInt("bridge", &bridge_frames_, 4, 80);
    ImGui::SameLine();
    if (ImGui::Button("Transition"))
      controller_.transition(take->id, second_take_, bridge_frames_, transition_prompt_,
                             request_.seed, request_.quality);
  }

  // Ruler and tracks.
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float width = std::max(50.0f, avail.x);
  ruler_ = {origin.x, origin.y, width, kRulerHeight};
  tracks_ = {origin.x, origin.y + kRulerHeight, width,
             std::max(kTrackHeight, avail.y - kRulerHeight)};
  TimelineView& view = controller_.timeline;
  if (std::abs(view.width() - width) > 0.5) view.setWidth(width);
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled({ruler_.x, ruler_.y}, {ruler_.x + width, ruler_.y + kRulerHeight},
                      IM_COL32(45, 47, 52, 255));
  draw->AddRectFilled({tracks_.x, tracks_.y}, {tracks_.x + width, tracks_.y + tracks_.h},
                      IM_COL32(32, 33, 37, 255));
  draw->PushClipRect({ruler_.x, ruler_.y}, {ruler_.x + width, tracks_.y + tracks_.h}, true);
  // The model's window: the frames one generation covers.
  if (const MotionService* s = controller_.service()) {
    const float a = timelineX(0), b = timelineX(s->maxFrames());
    draw->AddRectFilled({a, ruler_.y + kRulerHeight - 5}, {b, ruler_.y + kRulerHeight},
                        IM_COL32(90, 150, 230, 120));
  }
  for (int f : view.ticks()) {
    const float x = timelineX(f);
    draw->AddLine({x, ruler_.y + 12}, {x, ruler_.y + kRulerHeight}, IM_COL32(150, 150, 155, 255));
    char label[32];
    if (show_seconds_)
      std::snprintf(label, sizeof label, "%.2fs", f / static_cast<double>(kFps));
    else
      std::snprintf(label, sizeof label, "%d", f);
    draw->AddText({x + 3, ruler_.y + 1}, IM_COL32(190, 190, 195, 255), label);
  }
  // Takes: one row per track.
  for (const Take& t : controller_.project().takes) {
    const float y0 = tracks_.y + 2 + t.track * kTrackHeight, y1 = y0 + kTrackHeight - 4;
    const float x0 = timelineX(t.start_frame), x1 = timelineX(t.start_frame + t.frames());
    const bool selected = take && t.id == take->id;
    ImU32 fill = t.status == TakeStatus::kAccepted   ? IM_COL32(60, 130, 80, 255)
                 : t.status == TakeStatus::kRejected ? IM_COL32(90, 60, 60, 255)
                                                     : IM_COL32(70, 90, 130, 255);
    draw->AddRectFilled({x0, y0}, {x1, y1}, fill, 4);
    if (selected) draw->AddRect({x0, y0}, {x1, y1}, IM_COL32(255, 220, 120, 255), 4, 0, 2);
    if (t.id == second_take_)
      draw->AddRect({x0, y0}, {x1, y1}, IM_COL32(120, 220, 255, 255), 4, 0, 2);
    draw->AddText({std::max(x0, tracks_.x) + 5, y0 + 4}, IM_COL32(235, 235, 240, 255),
                  t.name.c_str());
  }
  // The mask, and the range being dragged.
  const auto shade = [&](int take_id, int b, int e, ImU32 colour) {
    const Take* t = controller_.project().find(take_id);
    if (!t) return;
    const float y0 = tracks_.y + 2 + t->track * kTrackHeight;
    draw->AddRectFilled({timelineX(t->start_frame + b), y0},
                        {timelineX(t->start_frame + e), y0 + kTrackHeight - 4}, colour);
  };
  if (mask) shade(mask->take, mask->begin, mask->end, IM_COL32(255, 170, 60, 110));
  const ImGuiIO& io = ImGui::GetIO();
  if (drag_ == Drag::kSelect && take) {
    const FrameSpan r = view.dragSelection(drag_x0_ - ruler_.x, io.MousePos.x - ruler_.x,
                                           take->start_frame + take->frames());
    shade(take->id, r.begin - take->start_frame, r.end - take->start_frame,
          IM_COL32(255, 255, 255, 60));
  }
  // Playhead.
  if (take) {
    const float x = timelineX(take->start_frame + playback.frame());
    draw->AddLine({x, ruler_.y}, {x, tracks_.y + tracks_.h}, IM_COL32(255, 90, 70, 255), 2);
  }
  draw->PopClipRect();

  // Interaction: one invisible button over ruler and tracks.
  ImGui::SetCursorScreenPos(origin);
  ImGui::InvisibleButton("##timeline", {width, kRulerHeight + tracks_.h},
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  const bool hovered = ImGui::IsItemHovered();
  const float mx = io.MousePos.x, my = io.MousePos.y;
  if (hovered && io.MouseWheel != 0)
    view.zoom(io.MouseWheel, mx - ruler_.x, io.KeyCtrl, io.KeyShift);
  if (ImGui::IsItemActivated()) {
    drag_x0_ = mx;
    if (ImGui::IsMouseDown(ImGuiMouseButton_Right)) {
      drag_ = Drag::kPan;
    } else if (my < tracks_.y) {
      drag_ = Drag::kScrub;
    } else {
      // Which take is under the mouse: click selects it (Ctrl+click: the transition partner);
      // a drag on the selected take masks frames.
      const int row = static_cast<int>((my - tracks_.y) / kTrackHeight);
      const double frame = view.xToFrame(mx - ruler_.x);
      int hit = 0;
      for (const Take& t : controller_.project().takes)
        if (t.track == row && frame >= t.start_frame && frame < t.start_frame + t.frames())
          hit = t.id;
      if (hit && io.KeyCtrl) {
        second_take_ = hit;
        drag_ = Drag::kNone;
      } else {
        if (hit && (!take || hit != take->id)) controller_.selectTake(hit);
        drag_ = hit ? Drag::kSelect : Drag::kNone;
      }
    }
  }
  if (ImGui::IsItemActive()) {
    if (drag_ == Drag::kPan) view.pan(io.MouseDelta.x);
    if (drag_ == Drag::kScrub && take)
      playback.seekFrame(static_cast<int>(std::floor(view.xToFrame(mx - ruler_.x))) -
                         take->start_frame);
  }
  if (ImGui::IsItemDeactivated()) {
    const Take* t = controller_.selectedTake();
    if (drag_ == Drag::kSelect && t) {
      FrameSpan r =
          view.dragSelection(drag_x0_ - ruler_.x, mx - ruler_.x, t->start_frame + t->frames());
      if (!r.empty())
        controller_.setMask(t->id, {r.begin - t->start_frame, r.end - t->start_frame});
      else  // a click on the take: the playhead goes there
        playback.seekFrame(static_cast<int>(std::floor(view.xToFrame(mx - ruler_.x))) -
                           t->start_frame);
    }
    drag_ = Drag::kNone;
  }
  ImGui::End();
}

}  // namespace xmogen::ui
