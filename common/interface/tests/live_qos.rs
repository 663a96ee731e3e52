//! The QoS, headers and type details in the document against what iceoryx2 records for
//! services the pipeline's own code (edm-bus) creates: an independent reading of every
//! number, including the builder literals of edm_ipc::stream that the generator cannot
//! read from the code (borrowed samples, safe overflow).

// Helpers of the test below: a failed unwrap is the test failing.
#![allow(clippy::unwrap_used)]

use edm_bus::{Bus, Message};
use edm_interface::NAMESPACE;
use edm_interface::model::{EventServiceDoc, HeaderDoc, Interface};
use edm_ipc::iceoryx2::prelude::{PortFactory, ServiceName, ZeroCopySend};
use edm_ipc::iceoryx2::service::static_config::message_type_details::TypeDetail;
use edm_ipc::testing::TestDomain;
use edm_ipc::{IpcNode, StreamSettings};
use edm_msgs::*;

const NS: &str = "qos1";

fn same_type(what: &str, detail: &TypeDetail, type_name: &str, size: u64, align: u64) {
    assert_eq!(detail.type_name().to_string(), type_name, "{what}");
    assert_eq!(detail.size() as u64, size, "{what}");
    assert_eq!(detail.alignment() as u64, align, "{what}");
}

fn same_header(what: &str, detail: &TypeDetail, h: &HeaderDoc) {
    same_type(what, detail, &h.type_name, h.size, h.align);
}

fn same_event_service(node: &IpcNode, name: &str, e: &EventServiceDoc) {
    assert_eq!(e.service_name.replace(NAMESPACE, NS), name);
    let sn = ServiceName::new(name).unwrap();
    let ev = node.node().service_builder(&sn).event().open().unwrap();
    let c = ev.static_config();
    assert_eq!(c.max_notifiers() as u64, e.max_notifiers, "{name}");
    assert_eq!(c.max_listeners() as u64, e.max_listeners, "{name}");
    assert_eq!(c.max_nodes() as u64, e.max_nodes, "{name}");
    assert_eq!(
        c.event_id_max_value() as u64,
        e.event_id_max_value,
        "{name}"
    );
    assert_eq!(
        c.deadline().map(|d| d.as_nanos() as u64),
        e.deadline_ns,
        "{name}"
    );
    let id = |x: Option<edm_ipc::iceoryx2::prelude::EventId>| x.map(|i| i.as_value() as u64);
    assert_eq!(
        id(c.notifier_created_event()),
        e.notifier_created_event,
        "{name}"
    );
    assert_eq!(
        id(c.notifier_dropped_event()),
        e.notifier_dropped_event,
        "{name}"
    );
    assert_eq!(id(c.notifier_dead_event()), e.notifier_dead_event, "{name}");
}

fn stream<T: Message>(node: &IpcNode, bus: &Bus<'_>, doc: &Interface) {
    let publisher = bus.publisher::<T>().unwrap();
    let name = bus.topics().name(T::TOPIC);
    let t = doc
        .topics
        .iter()
        .find(|t| t.topic == T::TOPIC.suffix())
        .unwrap();
    assert_eq!(t.service_name.replace(NAMESPACE, NS), name);
    let sn = ServiceName::new(&name).unwrap();
    let ps = node
        .node()
        .service_builder(&sn)
        .publish_subscribe::<T>()
        .open()
        .unwrap();
    let c = ps.static_config();
    let q = &t.qos;
    assert_eq!(
        c.subscriber_max_buffer_size() as u64,
        q.subscriber_max_buffer_size,
        "{name}"
    );
    assert_eq!(c.history_size() as u64, q.history_size, "{name}");
    assert_eq!(c.max_publishers() as u64, q.max_publishers, "{name}");
    assert_eq!(c.max_subscribers() as u64, q.max_subscribers, "{name}");
    assert_eq!(c.max_nodes() as u64, q.max_nodes, "{name}");
    assert_eq!(
        c.subscriber_max_borrowed_samples() as u64,
        q.subscriber_max_borrowed_samples,
        "{name}"
    );
    assert_eq!(c.has_safe_overflow(), q.enable_safe_overflow, "{name}");
    let m = doc.messages.iter().find(|m| m.name == t.payload).unwrap();
    let details = c.message_type_details();
    same_type(
        &name,
        &details.payload,
        &t.payload_type_name,
        m.size,
        m.align,
    );
    same_header(&name, &details.user_header, &t.user_header);
    same_event_service(node, &name, &t.event_service);
    drop(ps);
    drop(publisher);
}

fn rpc<Req, Resp>(node: &IpcNode, bus: &Bus<'_>, doc: &Interface, topic: Topic)
where
    Req: core::fmt::Debug + ZeroCopySend + 'static,
    Resp: core::fmt::Debug + ZeroCopySend + 'static,
{
    let server = bus.rpc_server::<Req, Resp>(topic).unwrap();
    let name = bus.topics().name(topic);
    let r = doc.rpcs.iter().find(|r| r.rpc == topic.suffix()).unwrap();
    assert_eq!(r.service_name.replace(NAMESPACE, NS), name);
    let sn = ServiceName::new(&name).unwrap();
    let rr = node
        .node()
        .service_builder(&sn)
        .request_response::<Req, Resp>()
        .request_user_header::<u128>()
        .open()
        .unwrap();
    let c = rr.static_config();
    let q = &r.qos;
    assert_eq!(c.max_clients() as u64, q.max_clients, "{name}");
    assert_eq!(c.max_servers() as u64, q.max_servers, "{name}");
    assert_eq!(c.max_nodes() as u64, q.max_nodes, "{name}");
    assert_eq!(
        c.max_active_requests_per_client() as u64,
        q.max_active_requests_per_client,
        "{name}"
    );
    assert_eq!(
        c.max_response_buffer_size() as u64,
        q.max_response_buffer_size,
        "{name}"
    );
    assert_eq!(
        c.max_loaned_requests() as u64,
        q.max_loaned_requests,
        "{name}"
    );
    assert_eq!(
        c.max_borrowed_responses_per_pending_response() as u64,
        q.max_borrowed_responses_per_pending_response,
        "{name}"
    );
    assert_eq!(
        c.has_safe_overflow_for_requests(),
        q.enable_safe_overflow_for_requests
    );
    assert_eq!(
        c.has_safe_overflow_for_responses(),
        q.enable_safe_overflow_for_responses
    );
    assert_eq!(
        c.does_support_fire_and_forget_requests(),
        q.enable_fire_and_forget_requests
    );
    let req = c.request_message_type_details();
    let resp = c.response_message_type_details();
    let size_of = |n: &str| {
        let m = doc.messages.iter().find(|m| m.name == n).unwrap();
        (m.size, m.align)
    };
    let (s, a) = size_of(&r.request);
    same_type(&name, &req.payload, &r.request_type_name, s, a);
    same_header(&name, &req.user_header, &r.request_user_header);
    let (s, a) = size_of(&r.response);
    same_type(&name, &resp.payload, &r.response_type_name, s, a);
    same_header(&name, &resp.user_header, &r.response_user_header);
    same_event_service(node, &name, &r.event_service);
    drop(rr);
    drop(server);
}

#[test]
fn documented_qos_is_what_iceoryx2_records_for_the_pipelines_services() {
    let doc = edm_interface::interface().unwrap();
    let domain = TestDomain::new().unwrap();
    {
        let node = IpcNode::create("qos-probe", domain.settings()).unwrap();
        let bus = Bus::new(&node, NS).unwrap();
        stream::<JointCommand>(&node, &bus, &doc);
        stream::<DisturbanceReport>(&node, &bus, &doc);
        stream::<WheelCommand>(&node, &bus, &doc);
        stream::<SaturationWarning>(&node, &bus, &doc);
        stream::<Event>(&node, &bus, &doc);
        stream::<Health>(&node, &bus, &doc);
        stream::<SimState>(&node, &bus, &doc);
        stream::<WheelTelemetry>(&node, &bus, &doc);
        rpc::<ModelInfoRequest, ModelInfoResponse>(&node, &bus, &doc, Topic::ModelInfo);
        rpc::<PlanRequest, PlanResponse>(&node, &bus, &doc, Topic::Plan);
        assert_eq!(doc.topics.len(), 8);
        assert_eq!(doc.rpcs.len(), 2);
        // The stream defaults the document starts from are the library's.
        assert_eq!(
            StreamSettings::latest_value().max_nodes as u64,
            doc.topics[5].qos.max_nodes
        );
    }
    assert!(
        domain.leftovers().unwrap().is_empty(),
        "{:?}",
        domain.leftovers()
    );
}
